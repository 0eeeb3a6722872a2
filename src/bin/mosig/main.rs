//! `mosig`: the command-line face of motion-signatures.
//!
//! Each subcommand lives in its own file and returns `Result<(), String>`; errors print to stderr
//! and exit with status 1, usage errors with status 2. `--help` after any subcommand prints its
//! usage; output into a closed pipe ends the program quietly with status 0.

mod bench_cycles;
mod bench_eval;
mod bench_parse;
mod bench_tensor;
mod cycles;
mod eval;
mod inspect;
mod manifest;
mod new_people;
mod synth;

const USAGE: &str = "usage:
  mosig inspect FILE.bvh [--json]
  mosig cycles FILE.bvh [--frames N] [--json] [--export OUT.bvh]
  mosig eval --data DIR [--labels PATTERN | --labels-file FILE] [--actions a,b,...] [--paper SPEC] [--json]
  mosig manifest DIR --out WWW_DATA_DIR
  mosig synth --data DIR OBSERVED.bvh... [--action A...] [--identity X] [--model-tempo] --out OUT_DIR
  mosig bench <parse|cycles|tensor|eval|all> DIR
  mosig bench cycles DIR --long-mb N   (the long clip at N MB instead of 100)";

/// What the benchmarks run on, for their reports.
const ENGINE: &str = if cfg!(target_family = "wasm") {
    "wasm32-wasip1"
} else {
    "native"
};

/// Makes output into a closed pipe (`mosig eval … | head`) end the program quietly with status 0,
/// as command-line tools do, instead of a panic message from `println!`.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// Returns the usage of a subcommand: its own lines for `eval`, else its line of [`USAGE`].
fn usage_of(command: &str) -> String {
    if command == "eval" {
        return eval::USAGE.to_string();
    }
    let line = USAGE
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("mosig {command} ")));
    line.map_or_else(|| USAGE.to_string(), |l| format!("usage: {}", l.trim()))
}

fn main() {
    quiet_on_broken_pipe();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((command, rest)) = args.split_first() else {
        eprintln!("{USAGE}");
        std::process::exit(2);
    };
    let known = ["inspect", "cycles", "eval", "manifest", "bench"];
    if known.contains(&command.as_str()) && rest.iter().any(|a| a == "--help" || a == "-h") {
        println!("{}", usage_of(command));
        return;
    }
    let result = match command.as_str() {
        "inspect" => inspect::run(rest),
        "cycles" => cycles::run(rest),
        "eval" => eval::run(rest),
        "manifest" => manifest::run(rest),
        "synth" => synth::run(rest),
        "bench" => bench(rest),
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            Ok(())
        }
        other => {
            eprintln!("unknown command '{other}'\n{USAGE}");
            std::process::exit(2);
        }
    };
    if let Err(message) = result {
        eprintln!("mosig {command}: {message}");
        std::process::exit(1);
    }
}

fn bench(args: &[String]) -> Result<(), String> {
    let Some((which, rest)) = args.split_first() else {
        return Err(format!("bench needs a topic\n{USAGE}"));
    };
    match which.as_str() {
        "parse" => bench_parse::run(rest),
        "cycles" => bench_cycles::run(rest),
        "tensor" => bench_tensor::run(rest),
        "eval" => bench_eval::run(rest),
        "all" => {
            bench_parse::run(rest)?;
            bench_cycles::run(rest)?;
            bench_tensor::run(rest)?;
            bench_eval::run(rest)
        }
        other => Err(format!("unknown bench topic '{other}'\n{USAGE}")),
    }
}
