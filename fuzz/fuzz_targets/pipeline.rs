//! Fuzzes everything a dropped file meets in the page (see `motion_signatures_fuzz::pipeline`):
//! added to a workspace holding a generated corpus, a model build, synthesis of a new person from
//! it, playback and export of the results, and recognition. No panic, no NaN or infinity in a
//! success, every refusal a typed error with a message.
//!
//! The first byte picks the input mode: even — the remaining bytes are the file as they are;
//! odd — they drive the structure-aware generator ([`motion_signatures_fuzz::rig::Spec`]), whose
//! BVH text is the file. At exit the number of inputs that reached each stage is printed.
//!
//! Run: `./build.sh fuzz [SECONDS]`.
#![no_main]

use std::sync::Once;

use arbitrary::{Arbitrary, Unstructured};
use libfuzzer_sys::fuzz_target;
use motion_signatures_fuzz::{pipeline, rig::Spec};

extern "C" fn print_stages() {
    eprintln!("pipeline stages: {}", pipeline::report());
}

fuzz_target!(|data: &[u8]| {
    static AT_EXIT: Once = Once::new();
    // SAFETY: registers a plain `extern "C"` function without arguments, as atexit expects.
    AT_EXIT.call_once(|| unsafe {
        libc::atexit(print_stages);
    });
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    if mode % 2 == 0 {
        pipeline::run(rest);
    } else if let Ok(spec) = Spec::arbitrary_take_rest(Unstructured::new(rest)) {
        pipeline::run(spec.to_bvh().as_bytes());
    }
});
