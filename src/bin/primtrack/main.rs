//! The `primtrack` command: parses arguments, runs one subcommand, prints the
//! error chain and maps failure to a non-zero exit code.

mod args;
mod cmd;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_on_closed_stdout();
    clean_up_on_signals();
    let cli = args::Cli::parse();
    let result = cmd::run(cli);
    // A signal's clean-up is under way (the run may have failed because of
    // it): let it finish and exit with the signal's code.
    while primtrack::fsio::interrupted() {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Messages name the paths the user gave, not our temporaries.
            let message = primtrack::fsio::user_message(&chain(&e));
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, `: `-joined, each cause said once: a message
/// that already ends with its cause's text (as primtrack's I/O errors do)
/// is not followed by it again.
fn chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.is_empty() {
            out = text;
        } else if !out.ends_with(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
    }
    out
}

/// On SIGINT, SIGTERM or SIGHUP, removes what the run was writing under
/// temporary names and exits as the signal would (128 + its number), so an
/// interrupted run leaves no partial output behind.
#[cfg(unix)]
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            primtrack::fsio::remove_pending();
            eprintln!("interrupted: unfinished output removed");
            std::process::exit(128 + signal);
        }
    });
}

#[cfg(not(unix))]
fn clean_up_on_signals() {}

/// `primtrack info x.bvh | head` closes stdout early, and Rust's print
/// macros then panic. A reader that stops reading is not an error of ours:
/// end quietly instead.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}
