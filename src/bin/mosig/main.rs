//! `mosig`: the command-line face of motion-signatures.
//!
//! Each subcommand lives in its own file and returns `Result<(), String>`; errors print to stderr
//! and exit with status 1, usage errors with status 2.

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
  mosig eval --data DIR [--labels PATTERN] [--actions a,b,...] [--json]
  mosig manifest DIR --out WWW_DATA_DIR
  mosig synth --data DIR OBSERVED.bvh... [--action A...] [--identity X] --out OUT_DIR
  mosig bench <parse|cycles|tensor|eval|all> DIR";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((command, rest)) = args.split_first() else {
        eprintln!("{USAGE}");
        std::process::exit(2);
    };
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
