//! Browser tests of the exported wasm API (`wasm-pack test --headless --chrome -- --test wasm`).
#![cfg(all(target_arch = "wasm32", target_os = "unknown"))]

use motion_signatures::wasm::{
    canonical_skeleton, merge_leave_one_out, version, Clip, Evaluation, FileBytes, Workspace,
};
use wasm_bindgen::JsCast;
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

/// Two-joint chain: a root that moves along X and turns 90° about Z in frame 2, a child 10 units
/// up its local Y, and an End Site 5 further. Channel order ZXY on the child like the Bandai files.
const CHAIN: &str = "HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n\tJOINT mixamorig:Spine 1\r\n\t{\r\n\t\tOFFSET 0 10 0\r\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 5 0\r\n\t\t}\r\n\t}\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: 0.0333333\r\n0 90 0 0 0 0 0 0 0\r\n3 90 0 90 0 0 0 0 0\r\n";

/// A small metre-unit rig (the skeleton module's fixture): mapped to centimetres, Y up.
const METRE_RIG: &str = include_str!("fixtures/skel_metre.bvh");

fn get(value: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(value, &JsValue::from_str(key)).expect("property readable")
}

#[wasm_bindgen_test]
fn parses_and_runs_forward_kinematics() {
    let clip = Clip::parse(CHAIN, Some("chain.bvh".into())).expect("fixture parses");
    assert_eq!(clip.frame_count(), 2);
    assert_eq!(clip.joint_count(), 2);
    assert!((clip.frame_time() - 0.0333333).abs() < 1e-12);
    assert_eq!(clip.joint_names(), vec!["Hips", "mixamorig:Spine 1"]);
    assert_eq!(clip.parents(), vec![-1, 0]);

    let p = clip.world_positions();
    assert_eq!(p.len(), 2 * 2 * 3);
    let expected = [
        // frame 1: root at (0, 90, 0), child 10 above it
        [0.0, 90.0, 0.0],
        [0.0, 100.0, 0.0],
        // frame 2: root at (3, 90, 0) turned 90° about Z, so local +Y points along world -X
        [3.0, 90.0, 0.0],
        [-7.0, 90.0, 0.0],
    ];
    for (k, want) in expected.iter().enumerate() {
        for axis in 0..3 {
            let got = p[k * 3 + axis];
            assert!(
                (f64::from(got) - want[axis]).abs() < 1e-4,
                "position {k} axis {axis}: {got} != {}",
                want[axis]
            );
        }
    }
}

#[wasm_bindgen_test]
fn bytes_and_written_text_parse_to_the_same_clip() {
    let from_bytes = Clip::from_bytes(CHAIN.as_bytes(), None).expect("bytes parse");
    let again = Clip::parse(&from_bytes.to_bvh(), None).expect("written text parses");
    assert_eq!(again.joint_names(), from_bytes.joint_names());
    let (a, b) = (from_bytes.world_positions(), again.world_positions());
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-4));
}

#[wasm_bindgen_test]
fn a_broken_file_throws_a_located_error() {
    let broken = CHAIN.replace("0 10 0", "0 ten 0");
    let error = match Clip::parse(&broken, Some("broken.bvh".into())) {
        Ok(_) => panic!("a non-number offset must be rejected"),
        Err(e) => e,
    };
    assert_eq!(
        get(&error, "file").as_string().as_deref(),
        Some("broken.bvh")
    );
    assert_eq!(get(&error, "line").as_f64(), Some(8.0));
    let message = get(&error, "message").as_string().expect("message");
    assert!(message.starts_with("broken.bvh: line 8"), "{message}");
    assert!(get(&error, "problem")
        .as_string()
        .is_some_and(|p| p.contains("ten")));

    let not_text = Clip::from_bytes(&[0x48, 0xff, 0xfe], Some("x.bvh".into()));
    assert!(not_text.is_err());
    assert!(!version().is_empty());
}

#[wasm_bindgen_test]
fn maps_a_rig_onto_the_canonical_skeleton_in_centimetres() {
    let skeleton = canonical_skeleton().expect("the skeleton converts");
    let parents: Vec<i32> = js_sys::Int32Array::from(get(&skeleton, "parents")).to_vec();
    assert_eq!(parents.len(), 21);
    assert_eq!(parents[0], -1, "the pelvis is the root");
    assert!(parents
        .iter()
        .enumerate()
        .skip(1)
        .all(|(j, &p)| p >= 0 && (p as usize) < j));
    let names = js_sys::Array::from(&get(&skeleton, "names"));
    assert_eq!(names.get(0).as_string().as_deref(), Some("pelvis"));

    let clip = Clip::parse(METRE_RIG, Some("skel_metre.bvh".into())).expect("fixture parses");
    let canonical = clip.canonical(None).expect("the rig maps");
    let frames = get(&canonical, "frames").as_f64().expect("frames") as usize;
    assert_eq!(frames, clip.frame_count());
    let p = js_sys::Float32Array::from(get(&canonical, "positions")).to_vec();
    assert_eq!(p.len(), frames * 21 * 3);
    let y = |j: usize| f64::from(p[j * 3 + 1]);
    // Pelvis 0.99 m above the file origin becomes about 90-100 cm above the floor; the head
    // (index 4) is above it and both ankles near the floor.
    assert!((60.0..130.0).contains(&y(0)), "pelvis height {} cm", y(0));
    assert!(y(4) > y(0) + 30.0, "head {} above pelvis {}", y(4), y(0));
    assert!(y(15) < 25.0 && y(19) < 25.0, "ankles {} {}", y(15), y(19));
    let mapping = get(&canonical, "mapping");
    assert!(get(&mapping, "units").is_object());

    let legless = Clip::parse(include_str!("fixtures/skel_nolegs.bvh"), None).expect("parses");
    let Err(error) = legless.canonical(Some("nolegs.bvh".into())) else {
        panic!("a rig without legs cannot map");
    };
    let message = get(&error, "message").as_string().unwrap_or_default();
    assert!(message.starts_with("nolegs.bvh: "), "{message}");
}

#[wasm_bindgen_test]
fn the_workspace_keeps_good_files_and_rejects_broken_ones_whole() {
    let mut ws = Workspace::new();
    let info = ws
        .add_file("skel_metre.bvh".into(), METRE_RIG.as_bytes())
        .expect("a mappable rig is kept");
    assert_eq!(get(&info, "index").as_f64(), Some(0.0));
    assert_eq!(get(&info, "frames").as_f64(), Some(8.0));
    // Eight standing frames hold no gait cycle: kept, with the reason.
    assert_eq!(get(&info, "cycles").as_f64(), Some(0.0));
    assert!(get(&info, "cycleError")
        .as_string()
        .is_some_and(|e| !e.is_empty()));
    assert!(ws.cycle(0).is_err(), "no cycle to play");

    let broken = METRE_RIG.replacen("OFFSET", "OFFSETS", 1);
    let Err(error) = ws.add_file("broken.bvh".into(), broken.as_bytes()) else {
        panic!("a broken file must be rejected");
    };
    assert_eq!(
        get(&error, "file").as_string().as_deref(),
        Some("broken.bvh")
    );
    assert!(ws
        .add_file(
            "nolegs.bvh".into(),
            include_bytes!("fixtures/skel_nolegs.bvh")
        )
        .is_err());
    assert_eq!(ws.file_count(), 1, "nothing of a rejected file is kept");

    let labels = js_sys::Object::new();
    js_sys::Reflect::set(
        &labels,
        &"person".into(),
        &"<img src=x onerror=alert(1)>".into(),
    )
    .unwrap();
    ws.set_labels(0, labels.into()).expect("labels set");
    let info = ws.file_info(0).expect("info");
    assert_eq!(
        get(&get(&info, "labels"), "person").as_string().as_deref(),
        Some("<img src=x onerror=alert(1)>")
    );
    assert!(ws.set_labels(0, JsValue::from_f64(3.0)).is_err());
    assert!(ws.file_info(5).is_err());
}

/// Values cross as the page reads them: plain objects (not `Map`s), typed arrays for positions,
/// `null` for a pattern that matched, and bad inputs throw naming what is wrong.
#[wasm_bindgen_test]
fn file_bytes_filled_through_memory_parse_and_add_as_add_file_does() {
    let bytes = FileBytes::new(METRE_RIG.len()).expect("a small file fits");
    assert_eq!(bytes.length(), METRE_RIG.len());
    let memory: js_sys::WebAssembly::Memory = wasm_bindgen::memory().unchecked_into();
    let buffer = memory.buffer();
    // The page fills the bytes the same way: a view on the module's memory at `ptr`.
    js_sys::Uint8Array::new_with_byte_offset_and_length(
        &buffer,
        bytes.ptr() as u32,
        bytes.length() as u32,
    )
    .copy_from(METRE_RIG.as_bytes());
    let heard = js_sys::Array::new();
    let push = js_sys::Function::new_with_args("f", "this.push(f)").bind0(&heard);
    let clip = bytes
        .parse(Some("skel_metre.bvh".into()), &push)
        .expect("the bytes parse");
    assert_eq!(clip.frame_count(), 8);
    assert_eq!(heard.length(), 0, "a small file has no progress to report");
    let mut ws = Workspace::new();
    let added = ws.add_clip("skel_metre.bvh".into(), clip).expect("kept");
    let mut other = Workspace::new();
    let direct = other
        .add_file("skel_metre.bvh".into(), METRE_RIG.as_bytes())
        .expect("kept");
    assert_eq!(
        js_sys::JSON::stringify(&added).ok(),
        js_sys::JSON::stringify(&direct).ok()
    );

    let Err(error) = FileBytes::new(0).and_then(|b| b.parse(Some("empty.bvh".into()), &push))
    else {
        panic!("no bytes are no BVH");
    };
    assert_eq!(
        get(&error, "file").as_string().as_deref(),
        Some("empty.bvh")
    );
    assert!(
        FileBytes::new(usize::MAX).is_err(),
        "too much memory is an error, not an abort"
    );
}

#[wasm_bindgen_test]
fn the_workspace_speaks_the_pages_shapes() {
    use wasm_bindgen::JsCast;
    let skeleton = canonical_skeleton().expect("the skeleton converts");
    assert!(get(&skeleton, "parents").is_instance_of::<js_sys::Int32Array>());
    assert!(js_sys::Array::is_array(&get(&skeleton, "names")));
    let clip = Clip::parse(METRE_RIG, None).expect("parses");
    let canonical = clip.canonical(None).expect("maps");
    assert!(get(&canonical, "positions").is_instance_of::<js_sys::Float32Array>());
    assert!(get(&get(&canonical, "mapping"), "joints").is_instance_of::<js_sys::Array>());
    assert!(!get(&canonical, "mapping").is_instance_of::<js_sys::Map>());

    let mut ws = Workspace::new();
    let methods = js_sys::Array::from(&ws.methods().expect("methods"));
    assert_eq!(
        get(&methods.get(0), "name").as_string().as_deref(),
        Some("best")
    );
    assert!(get(&methods.get(1), "description").is_string());

    ws.add_file("run_old.bvh".into(), METRE_RIG.as_bytes())
        .expect("kept");
    ws.add_file("other.bvh".into(), METRE_RIG.as_bytes())
        .expect("kept");
    let misses = ws
        .apply_pattern("{action}_{person}", &[0, 1])
        .expect("parses");
    assert!(misses[0].is_null(), "a match is null");
    assert!(misses[1].as_string().is_some_and(|m| !m.is_empty()));
    let labels = get(&ws.file_info(0).expect("info"), "labels");
    assert!(!labels.is_instance_of::<js_sys::Map>());
    assert_eq!(get(&labels, "person").as_string().as_deref(), Some("old"));
    assert!(get(&ws.file_info(1).expect("info"), "cycleError").is_string());

    let not_strings = js_sys::JSON::parse(r#"{ "person": 3 }"#).unwrap();
    let e = ws.set_labels(0, not_strings).unwrap_err();
    let message = get(&e, "message").as_string().unwrap_or_default();
    assert!(
        message.starts_with("labels must be an object of strings"),
        "{message}"
    );

    let options = js_sys::JSON::parse(r#"{ "method": "plain", "personRank": 2.5 }"#).unwrap();
    let e = ws.build(options, &[0]).unwrap_err();
    let message = get(&e, "message").as_string().unwrap_or_default();
    assert!(message.contains("personRank"), "{message}");
    let e = ws.build(JsValue::UNDEFINED, &[0]).unwrap_err();
    assert_eq!(get(&e, "file").as_string().as_deref(), Some("run_old.bvh"));
    assert!(get(&e, "problem").is_string());
    let e = ws.motion(0).unwrap_err();
    assert!(get(&e, "message")
        .as_string()
        .is_some_and(|m| m.contains("no synthesized motion 0")));
}

/// A clip's own cycle (what the viewer build gives `<motion-figure>`) fails with the file named
/// when there is no cycle or no mappable rig.
#[wasm_bindgen_test]
fn a_clip_without_a_cycle_or_a_rig_says_why() {
    let standing = Clip::parse(METRE_RIG, None).expect("parses");
    let Err(error) = standing.cycle(Some("standing.bvh".into())) else {
        panic!("eight standing frames hold no cycle");
    };
    assert_eq!(
        get(&error, "file").as_string().as_deref(),
        Some("standing.bvh")
    );
    let message = js_sys::Error::from(error).message().as_string().unwrap();
    assert!(message.starts_with("standing.bvh: "), "{message}");
    let nolegs = String::from_utf8(include_bytes!("fixtures/skel_nolegs.bvh").to_vec()).unwrap();
    let clip = Clip::parse(&nolegs, None).expect("parses");
    assert!(
        clip.cycle(None).is_err(),
        "a rig without legs has no canonical skeleton"
    );
}

/// The leave-one-out table's hand-over to workers rejects bytes that are no snapshot or part with
/// a readable error (the page test runs the whole table on two workers).
#[wasm_bindgen_test]
fn table_parts_reject_foreign_bytes() {
    let message = |e: JsValue| get(&e, "message").as_string().unwrap_or_default();
    let Err(e) = Evaluation::new(b"MOSIGEV2 and then nothing") else {
        panic!("a cut snapshot must be rejected");
    };
    assert!(message(e).contains("evaluation snapshot, byte"));
    let Err(e) = merge_leave_one_out(vec![js_sys::Uint8Array::from(&b"{}"[..])], false) else {
        panic!("bytes that are no part must be rejected");
    };
    assert!(message(e).contains("not one"));
    let Err(e) = merge_leave_one_out(Vec::new(), true) else {
        panic!("no parts is no table");
    };
    assert!(message(e).contains("no parts"));
    let mut ws = Workspace::new();
    assert!(ws.leave_one_out_snapshot(&[]).is_err(), "no files, no grid");
}

/// The HOSVD in the browser runs the f64x2 SIMD matrix kernel (wasm only): factors orthonormal,
/// full-rank reconstruction exact, and the same singular values as a known diagonal tensor.
#[wasm_bindgen_test]
fn hosvd_in_the_browser_is_orthonormal_and_exact() {
    use motion_signatures::tensor::{Hosvd, HosvdOptions, Tensor};
    // Sizes past the kernel's register and cache blocks, with a strided (transposed) unfolding.
    let t = Tensor::from_fn(vec![7, 5, 301], |i| {
        let x = (i[0] * 131 + i[1] * 17 + i[2] * 7 + 1) as f64;
        (x * 0.618_033_988_75).fract() - 0.5
    })
    .unwrap();
    let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
    for (n, u) in h.factors.iter().enumerate() {
        let gram = u.transpose() * u;
        for i in 0..gram.nrows() {
            for j in 0..gram.ncols() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (gram[(i, j)] - want).abs() < 1e-12,
                    "mode {n}: UᵀU[{i},{j}] = {}",
                    gram[(i, j)]
                );
            }
        }
    }
    let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
    assert!(err < 1e-12, "full-rank reconstruction error {err}");
    // A diagonal tensor's mode-1 singular values are its diagonal entries, sorted.
    let d = Tensor::from_fn(vec![3, 3, 3], |i| {
        if i[0] == i[1] && i[1] == i[2] {
            [2.0, 5.0, 3.0][i[0]]
        } else {
            0.0
        }
    })
    .unwrap();
    let hd = Hosvd::new(&d, &HosvdOptions::default()).unwrap();
    for (got, want) in hd.singular_values[0].iter().zip([5.0, 3.0, 2.0]) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
}
