//! Fuzzes the BVH reader, forward kinematics, the writer and the canonical-skeleton mapping: any
//! input must give Ok or Err without panicking, and whatever parses must survive FK, the
//! mapping, and an exact write → parse round trip.
//!
//! Run: `./build.sh fuzz [SECONDS]` (both targets; seeds from `tests/fixtures/` and generated
//! walks, see `docs/fuzzing.md`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use motion_signatures::bvh::{self, Bvh};
use motion_signatures::skeleton;

fn without_lines(mut b: Bvh) -> Bvh {
    b.joints.iter_mut().for_each(|j| j.line = 0);
    b
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(b) = bvh::parse(&text) else {
        return;
    };
    assert_eq!(b.motion.len(), b.frame_count() * b.channel_count);
    let positions = b.world_positions();
    assert_eq!(positions.data.len(), b.frame_count() * b.joints.len());
    // Ok or a readable error; either way no panic.
    if let Err(e) = skeleton::map(&b) {
        assert!(!e.to_string().is_empty());
    }
    let written = bvh::write(&b);
    let again = match bvh::parse(&written) {
        Ok(again) => again,
        Err(e) => panic!("the written file does not parse: {e}\n{written}"),
    };
    assert_eq!(positions, again.world_positions());
    assert!(
        without_lines(again) == without_lines(b),
        "round trip changed the file"
    );
});
