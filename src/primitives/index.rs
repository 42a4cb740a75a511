//! Nearest-point search in a primitive's latent space.
//!
//! The tracker asks for the nearest stored point once per particle per frame,
//! so this is the hot path: a kiddo k-d tree, one monomorphized tree type per
//! latent dimension from 1 to [`MAX_TREE_DIMS`]. kiddo needs the dimension at
//! compile time; above that (never the case with the default variance on
//! our data) the exact brute-force scan is used. Queries do not allocate.

use kiddo::{ImmutableKdTree, SquaredEuclidean};

/// Largest latent dimension served by a k-d tree.
pub const MAX_TREE_DIMS: usize = 20;

macro_rules! latent_index {
    ($($k:literal => $v:ident),* $(,)?) => {
        /// A k-d tree over `n x k` points, or none (brute force).
        pub(crate) enum LatentIndex {
            $(
                /// Tree for this latent dimension.
                $v(Box<ImmutableKdTree<f64, $k>>),
            )*
            /// No tree: brute force over the points.
            Brute,
        }

        impl LatentIndex {
            /// Builds the index of `points` (`n x k`, row-major).
            pub(crate) fn build(points: &[f64], k: usize) -> LatentIndex {
                if k == 0 || points.is_empty() || points.len() % k != 0 {
                    return LatentIndex::Brute;
                }
                match k {
                    $(
                        $k => {
                            let rows: Vec<[f64; $k]> = points
                                .chunks_exact($k)
                                .map(|c| {
                                    let mut a = [0.0; $k];
                                    a.copy_from_slice(c);
                                    a
                                })
                                .collect();
                            match ImmutableKdTree::<f64, $k>::new_from_slice(&rows) {
                                Ok(t) => LatentIndex::$v(Box::new(t)),
                                // Only an item count beyond u32 fails; the scan is still exact.
                                Err(_) => LatentIndex::Brute,
                            }
                        }
                    )*
                    _ => LatentIndex::Brute,
                }
            }

            /// Nearest point to `z` and its squared distance; `None` means
            /// the caller must scan (no tree for this dimension).
            #[inline]
            pub(crate) fn nearest(&self, z: &[f64]) -> Option<(usize, f64)> {
                match self {
                    $(
                        LatentIndex::$v(t) => {
                            let q: &[f64; $k] = z.get(..$k)?.try_into().ok()?;
                            let r = t.query(q).nearest_one::<SquaredEuclidean<f64>>().execute();
                            Some((r.item as usize, r.distance))
                        }
                    )*
                    LatentIndex::Brute => None,
                }
            }

            /// True when a tree serves the queries.
            pub(crate) fn has_tree(&self) -> bool {
                !matches!(self, LatentIndex::Brute)
            }
        }
    };
}

latent_index!(
    1 => K1, 2 => K2, 3 => K3, 4 => K4, 5 => K5, 6 => K6, 7 => K7, 8 => K8, 9 => K9, 10 => K10,
    11 => K11, 12 => K12, 13 => K13, 14 => K14, 15 => K15, 16 => K16, 17 => K17, 18 => K18,
    19 => K19, 20 => K20,
);

impl std::fmt::Debug for LatentIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.has_tree() {
            "LatentIndex(kd-tree)"
        } else {
            "LatentIndex(brute)"
        })
    }
}

/// Exact nearest point by scanning every row of `points` (`n x k`); the
/// reference the k-d tree is tested against, and the fallback.
pub fn nearest_brute_force(points: &[f64], k: usize, z: &[f64]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    if k == 0 {
        return (0, 0.0);
    }
    for (i, p) in points.chunks_exact(k).enumerate() {
        let d: f64 = p.iter().zip(z).map(|(a, b)| (a - b) * (a - b)).sum();
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}
