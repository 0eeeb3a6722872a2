//! The page's workspace in plain Rust: files from bytes (real Bandai Namco clips and the small
//! fixtures), labels and patterns, model build, synthesis, recognition, forgetting, export and the
//! leave-one-out cache.

mod common;
#[path = "common/transform.rs"]
mod transform;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use motion_signatures::model::Method;
use motion_signatures::skeleton::Motion;
use motion_signatures::workspace::{
    merge_leave_one_out, parse_bvh, ActionMotion, BuildOptions, Evaluation, Labels, Synthesized,
    Workspace, WorkspaceError,
};

/// People of the test grid (styles whose six locomotion clips each hold a full cycle).
const PEOPLE: [&str; 5] = ["happy", "sad", "angry", "old", "active"];
/// A person left out of the model, to be synthesized from one observed clip.
const NEW_PERSON: &str = "childish";
const ACTIONS: [&str; 6] = motion_signatures::eval::LOCOMOTION;

/// Returns a dataset-1 clip's bytes by name (`walk`, `old`, `001`), read once for all tests.
fn clip(action: &str, person: &str, take: &str) -> (String, &'static [u8]) {
    static FILES: OnceLock<BTreeMap<String, Vec<u8>>> = OnceLock::new();
    let files = FILES.get_or_init(|| {
        common::bvh_files(&["bandai-namco/dataset-1"])
            .unwrap_or_default()
            .into_iter()
            .filter_map(|p| {
                let name = p.file_name()?.to_string_lossy().to_string();
                let keep = PEOPLE.iter().chain([&NEW_PERSON]).any(|s| name.contains(s));
                keep.then(|| (name, std::fs::read(&p).expect("readable")))
            })
            .collect()
    });
    let name = format!("dataset-1_{action}_{person}_{take}.bvh");
    let bytes = files
        .get(&name)
        .unwrap_or_else(|| panic!("{name} is not in the shared data"));
    (name, bytes)
}

/// Whether dataset-1 is there (reported and skipped when not; a failure with `CI=true`).
fn have_data() -> bool {
    common::require("bandai-namco/dataset-1").is_some()
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(format!(
        "{}/tests/fixtures/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("fixture readable")
}

/// A workspace holding the test grid (take 001 of every person × action), labelled by the
/// default pattern; returns it with the grid's file indices.
fn grid() -> (Workspace, Vec<usize>) {
    let mut ws = Workspace::new();
    let mut files = Vec::new();
    for person in PEOPLE {
        for action in ACTIONS {
            let (name, bytes) = clip(action, person, "001");
            let info = ws.add_file(&name, bytes).expect("a real clip loads");
            assert!(info.cycles > 0, "{name} holds a cycle");
            files.push(info.index);
        }
    }
    let misses = ws
        .apply_pattern("dataset-1_{action}_{person}_{take}", &files)
        .expect("the pattern parses");
    assert!(misses.iter().all(Option::is_none), "{misses:?}");
    (ws, files)
}

/// Adds a clip labelled by its name; returns its index.
fn add_labelled(ws: &mut Workspace, action: &str, person: &str, take: &str) -> usize {
    let (name, bytes) = clip(action, person, take);
    let index = ws.add_file(&name, bytes).expect("loads").index;
    ws.set_labels(
        index,
        labels(&[("person", person), ("action", action), ("take", take)]),
    )
    .expect("labels set");
    index
}

fn labels(pairs: &[(&str, &str)]) -> Labels {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn options(json: &str) -> BuildOptions {
    serde_json::from_str(json).expect("valid options")
}

#[test]
fn a_real_clip_is_added_with_its_cycles() {
    if !have_data() {
        return;
    }
    let mut ws = Workspace::new();
    let (name, bytes) = clip("walk", "old", "001");
    let info = ws.add_file(&name, bytes).expect("loads");
    assert_eq!((info.index, info.name.as_str()), (0, name.as_str()));
    assert_eq!(info.units, "cm");
    assert!(info.frames > 60, "{} frames", info.frames);
    assert!((info.frame_time - 1.0 / 30.0).abs() < 1e-6);
    assert!(info.cycles >= 1 && info.representative < info.cycles);
    assert_eq!(info.cycle_seconds.len(), info.cycles);
    assert_eq!(
        info.cycles_found, info.cycles,
        "a short clip keeps every cycle"
    );
    assert!(
        info.cycle_seconds.iter().all(|s| (0.6..2.0).contains(s)),
        "a walking cycle lasts about a second: {:?}",
        info.cycle_seconds
    );
    assert_eq!(info.cycle_error, None);
    assert!(info.labels.is_empty());
    assert_eq!(ws.file_info(0).expect("info"), info);

    let playback = ws.cycle(0).expect("its cycle plays");
    assert_eq!(playback.positions.len(), playback.frames * 21);
    let travel = playback.loop_shift[0].hypot(playback.loop_shift[2]);
    assert!(
        (40.0..250.0).contains(&travel),
        "a walking cycle travels a stride pair: {travel} cm"
    );
    // The free function a single clip uses gives the same loop.
    let bvh = parse_bvh(bytes, Some(&name)).expect("parses");
    let alone = motion_signatures::workspace::clip_cycle(&bvh, Some(&name)).expect("cycle");
    assert_eq!(alone, playback);
}

#[test]
fn bad_files_are_rejected_whole_with_the_file_named() {
    if !have_data() {
        return;
    }
    let mut ws = Workspace::new();
    let good = String::from_utf8(clip("walk", "sad", "001").1.to_vec()).unwrap();

    let broken = good.replacen("OFFSET", "OFFSET x", 1);
    match ws.add_file("broken.bvh", broken.as_bytes()) {
        Err(WorkspaceError::Bvh(e)) => {
            assert_eq!(e.file.as_deref(), Some("broken.bvh"));
            assert!(e.line > 1, "line {}", e.line);
            let message = WorkspaceError::Bvh(e.clone()).to_string();
            assert!(message.starts_with("broken.bvh: line "), "{message}");
        }
        other => panic!("a non-number offset must be a BVH error: {other:?}"),
    }

    let mut bytes = good.as_bytes()[..200].to_vec();
    bytes.extend([0xff, 0xfe]);
    let e = ws.add_file("binary.bvh", &bytes).unwrap_err();
    assert_eq!(
        e,
        WorkspaceError::NotText {
            file: Some("binary.bvh".into()),
            offset: 200
        }
    );
    assert_eq!(e.file(), Some("binary.bvh"));
    assert!(e.to_string().starts_with("binary.bvh: not UTF-8"), "{e}");

    let e = ws
        .add_file("nolegs.bvh", &fixture("skel_nolegs.bvh"))
        .unwrap_err();
    assert!(
        matches!(&e, WorkspaceError::Skeleton { file: Some(f), .. } if f == "nolegs.bvh"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("nolegs.bvh: "), "{e}");
    assert!(!e.problem().starts_with("nolegs.bvh"), "{}", e.problem());
    assert_eq!(ws.file_count(), 0, "nothing of a rejected file is kept");

    // A byte order mark is skipped, not an error.
    let mut bom = vec![0xef, 0xbb, 0xbf];
    bom.extend(good.as_bytes());
    assert!(ws.add_file("bom.bvh", &bom).is_ok());
    assert_eq!(ws.file_count(), 1);
}

#[test]
fn a_clip_without_a_cycle_is_kept_with_the_reason() {
    let mut ws = Workspace::new();
    let info = ws
        .add_file("skel_metre.bvh", &fixture("skel_metre.bvh"))
        .expect("a mappable rig is kept");
    assert_eq!((info.frames, info.cycles), (8, 0));
    assert_eq!(info.units, "m");
    let reason = info
        .cycle_error
        .expect("eight standing frames hold no cycle");
    assert!(!reason.is_empty());
    let e = ws.cycle(0).unwrap_err();
    assert!(
        matches!(&e, WorkspaceError::Cycle { file: Some(f), .. } if f == "skel_metre.bvh"),
        "{e:?}"
    );
    assert_eq!(e.problem(), reason);
    // It cannot join a model either, and says which file.
    ws.set_labels(0, labels(&[("person", "a"), ("action", "stand")]))
        .unwrap();
    let e = ws.build(&BuildOptions::default(), &[0]).unwrap_err();
    assert_eq!(e.file(), Some("skel_metre.bvh"));
    assert_eq!(
        ws.cycle(1).unwrap_err(),
        WorkspaceError::NoFile { index: 1, count: 1 }
    );
}

#[test]
fn labels_and_patterns_label_files_and_bad_ones_change_nothing() {
    if !have_data() {
        return;
    }
    let mut ws = Workspace::new();
    let (walk, bytes) = clip("walk", "happy", "001");
    ws.add_file(&walk, bytes).unwrap();
    ws.add_file("mine/happy-run.bvh", clip("run", "happy", "001").1)
        .unwrap();

    let misses = ws
        .apply_pattern("dataset-1_{action}_{person}_{take}", &[0, 1])
        .unwrap();
    assert_eq!(misses[0], None);
    assert!(misses[1].as_deref().is_some_and(|m| !m.is_empty()));
    let walk_labels = labels(&[("action", "walk"), ("person", "happy"), ("take", "001")]);
    assert_eq!(ws.file_info(0).unwrap().labels, walk_labels);
    assert!(
        ws.file_info(1).unwrap().labels.is_empty(),
        "a miss keeps its labels"
    );

    // Directories and the extension are ignored.
    let misses = ws.apply_pattern("{person}-{action}", &[1]).unwrap();
    assert_eq!(misses, vec![None]);
    let run = labels(&[("action", "run"), ("person", "happy")]);
    assert_eq!(ws.file_info(1).unwrap().labels, run);

    // A malformed pattern, or an unknown file among good ones, changes nothing.
    assert!(matches!(
        ws.apply_pattern("{person", &[0, 1]),
        Err(WorkspaceError::Pattern(_))
    ));
    assert_eq!(
        ws.apply_pattern("{action}", &[0, 7]),
        Err(WorkspaceError::NoFile { index: 7, count: 2 })
    );
    assert_eq!(ws.file_info(0).unwrap().labels, walk_labels);
    assert_eq!(ws.file_info(1).unwrap().labels, run);

    let odd = labels(&[("person", "<img src=x onerror=alert(1)>")]);
    ws.set_labels(1, odd.clone()).unwrap();
    assert_eq!(ws.file_info(1).unwrap().labels, odd);
    assert_eq!(
        ws.set_labels(2, Labels::new()),
        Err(WorkspaceError::NoFile { index: 2, count: 2 })
    );
}

#[test]
fn build_options_are_read_from_the_pages_object_and_name_the_bad_one() {
    assert_eq!(options("{}"), BuildOptions::default());
    assert_eq!(
        options(r#"{ "method": null, "personRank": null, "actionRank": null, "ridge": null }"#),
        BuildOptions::default()
    );
    let o = options(r#"{ "method": "plain", "personRank": 3, "actionRank": 2.0, "ridge": 0.5 }"#);
    assert_eq!(o.method.as_deref(), Some("plain"));
    assert_eq!(
        (o.person_rank, o.action_rank, o.ridge),
        (Some(3), Some(2), Some(0.5))
    );
    for (json, named) in [
        (r#"{ "personRank": 2.5 }"#, "personRank"),
        (r#"{ "actionRank": -1 }"#, "actionRank"),
        (r#"{ "personRank": "3" }"#, "personRank"),
        (r#"{ "ridge": "strong" }"#, "ridge"),
        (r#"{ "method": 4 }"#, "method"),
    ] {
        let e = serde_json::from_str::<BuildOptions>(json).unwrap_err();
        assert!(e.to_string().contains(named), "{json}: {e}");
    }
}

#[test]
fn a_model_is_built_from_labelled_files_and_a_failed_build_keeps_the_last() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    assert_eq!(
        ws.recognize(0).unwrap_err(),
        WorkspaceError::NoModel,
        "nothing to recognize with before a build"
    );
    let m = ws.build(&BuildOptions::default(), &files).expect("builds");
    assert_eq!(m.people, PEOPLE, "people in the order their files came");
    assert_eq!(m.actions.len(), ACTIONS.len());
    assert!(ACTIONS.iter().all(|a| m.actions.iter().any(|x| x == a)));
    assert_eq!(
        m.method,
        Method::BEST.name(),
        "best names the method it stands for"
    );
    assert_eq!(m.person_coords.len(), PEOPLE.len());
    assert_eq!(m.action_coords.len(), ACTIONS.len());
    assert!(m
        .person_coords
        .iter()
        .all(|c| c.len() <= 2 && !c.is_empty()));
    let names: Vec<&str> = m.spectra.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.last(), Some(&"features"));
    assert!(names.contains(&"person") && names.contains(&"action"));
    for s in &m.spectra {
        assert!(
            s.values.windows(2).all(|w| w[0] >= w[1] - 1e-9),
            "{} spectrum sorted",
            s.name
        );
    }

    // Every training file is recognized as its own person and action.
    for &i in &files {
        let r = ws.recognize(i).unwrap();
        let l = ws.file_info(i).unwrap().labels;
        assert_eq!(
            (r.person.as_str(), r.action.as_str()),
            (l["person"].as_str(), l["action"].as_str())
        );
        assert_eq!(r.distances.len(), PEOPLE.len());
        assert_eq!(r.residuals.len(), ACTIONS.len());
    }

    let best = ws.recognize(files[0]).unwrap();
    let plain = ws
        .build(&options(r#"{ "method": "plain" }"#), &files)
        .unwrap();
    assert_eq!(plain.method, "plain");
    let recognized = ws.recognize(files[0]).unwrap();
    assert_ne!(recognized.distances, best.distances, "another model");

    // Failed builds: an unknown method, a file without labels, no files. The plain model stays.
    let e = ws
        .build(&options(r#"{ "method": "magic" }"#), &files)
        .unwrap_err();
    assert!(
        matches!(
            e,
            WorkspaceError::BadOption {
                option: "method",
                ..
            }
        ),
        "{e:?}"
    );
    let (name, bytes) = clip("walk", NEW_PERSON, "001");
    let unlabelled = ws.add_file(&name, bytes).unwrap().index;
    let with_it: Vec<usize> = files.iter().copied().chain([unlabelled]).collect();
    assert_eq!(
        ws.build(&BuildOptions::default(), &with_it).unwrap_err(),
        WorkspaceError::MissingLabel {
            file: name.clone(),
            field: "person"
        }
    );
    assert_eq!(
        ws.build(&BuildOptions::default(), &[]).unwrap_err(),
        WorkspaceError::NoFiles
    );
    let e = ws.synthesize_person(&[unlabelled], false).unwrap_err();
    assert!(
        matches!(&e, WorkspaceError::UnknownLabel { file, field: "action", .. } if *file == name),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(&format!("{name}: its action")),
        "{e}"
    );
    assert_eq!(
        ws.recognize(files[0]).unwrap(),
        recognized,
        "the plain model is still built"
    );
}

#[test]
fn a_new_person_is_synthesized_from_one_clip_and_comes_close_to_the_real_ones() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    ws.build(&BuildOptions::default(), &files).unwrap();
    let real: Vec<usize> = ACTIONS
        .iter()
        .map(|a| add_labelled(&mut ws, a, NEW_PERSON, "001"))
        .collect();
    let walk = real[0];
    let out = ws.synthesize_person(&[walk], false).expect("synthesizes");
    assert_eq!(out.motions.len(), ACTIONS.len());
    assert!(out.motions.iter().all(|m| m.mirrored == Some(false)));
    let mut ids: Vec<usize> = out.motions.iter().map(|m| m.id).collect();
    ids.dedup();
    assert_eq!(ids.len(), ACTIONS.len(), "one id per motion");

    // Each synthesized action plays, and is nearer the person's real clip than the other
    // people's clips of that action are on average (mean over the six actions).
    let (mut own, mut others) = (0.0, 0.0);
    for m in &out.motions {
        let k = ACTIONS.iter().position(|a| *a == m.action).unwrap();
        let c = ws.compare(m.id, real[k]).unwrap();
        assert!(c.mpjpe.is_finite() && c.duration.is_finite() && c.root_velocity.is_finite());
        own += c.mpjpe / ACTIONS.len() as f64;
        let same: Vec<f64> = files
            .iter()
            .filter(|&&i| ws.file_info(i).unwrap().labels["action"] == m.action)
            .map(|&i| ws.compare(m.id, i).unwrap().mpjpe)
            .collect();
        assert_eq!(same.len(), PEOPLE.len());
        others += same.iter().sum::<f64>() / (same.len() * ACTIONS.len()) as f64;
        let playback = ws.motion(m.id).unwrap();
        assert_eq!(playback.positions.len(), playback.frames * 21);
    }
    assert!(
        own < 0.9 * others,
        "own real clips {own:.2} cm, other people's {others:.2} cm"
    );

    // The nearest file is the candidate of the smallest single distance.
    let candidates: Vec<usize> = files.iter().chain(&real).copied().collect();
    let walk_id = out.motions[0].id;
    let nearest = ws.nearest(walk_id, &candidates).unwrap();
    let best = candidates
        .iter()
        .map(|&i| ws.nearest(walk_id, &[i]).unwrap())
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .unwrap();
    assert_eq!(nearest, best);
    assert!(nearest.distance > 0.0);
    assert_eq!(
        ws.nearest(walk_id, &[]).unwrap_err(),
        WorkspaceError::NoCandidates
    );

    // Exported BVH parses again and maps onto the canonical skeleton.
    let text = ws.export_bvh(out.motions[4].id).unwrap();
    let bvh = parse_bvh(text.as_bytes(), Some("synthesized.bvh")).expect("parses");
    let (motion, _) = Motion::from_bvh(&bvh).expect("maps");
    assert_eq!(motion.frames, ws.motion(out.motions[4].id).unwrap().frames);

    // Forgotten motions are gone; the others stay; unknown ids are ignored.
    ws.forget(&[ids[0], ids[1], 10_000]);
    assert_eq!(
        ws.motion(ids[0]).unwrap_err(),
        WorkspaceError::NoMotion { id: ids[0] }
    );
    assert_eq!(
        ws.export_bvh(ids[1]).unwrap_err(),
        WorkspaceError::NoMotion { id: ids[1] }
    );
    assert!(ws.motion(ids[2]).is_ok());
    let again = ws.synthesize_person(&[walk], false).unwrap();
    assert!(
        again.motions.iter().all(|m| !ids.contains(&m.id)),
        "ids are never reused"
    );
}

#[test]
fn the_mirror_prior_mirrors_an_observed_side_walk() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    ws.build(&BuildOptions::default(), &files).unwrap();
    let left = add_labelled(&mut ws, "walk-left", NEW_PERSON, "001");
    let right = add_labelled(&mut ws, "walk-right", NEW_PERSON, "001");
    let with = ws.synthesize_person(&[left], true).unwrap();
    let without = ws.synthesize_person(&[left], false).unwrap();
    let find = |s: &Synthesized<ActionMotion>, action: &str| {
        let m = s.motions.iter().find(|m| m.action == action).unwrap();
        (m.id, m.mirrored)
    };
    let (mirrored, flag) = find(&with, "walk-right");
    assert_eq!(flag, Some(true));
    assert_eq!(find(&with, "walk").1, Some(false));
    assert_eq!(find(&with, "walk-left").1, Some(false));
    let (modelled, flag) = find(&without, "walk-right");
    assert_eq!(flag, Some(false));
    let (a, b) = (
        ws.compare(mirrored, right).unwrap().mpjpe,
        ws.compare(modelled, right).unwrap().mpjpe,
    );
    assert!(
        a < b,
        "the mirrored walk-left ({a} cm) beats the model ({b} cm) on the real walk-right"
    );
}

#[test]
fn a_new_action_and_a_blend_are_synthesized_for_known_people() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    // Leave out every dash: the model learns five actions, then a happy dash arrives.
    let no_dash: Vec<usize> = files
        .iter()
        .copied()
        .filter(|&i| ws.file_info(i).unwrap().labels["action"] != "dash")
        .collect();
    let m = ws.build(&BuildOptions::default(), &no_dash).unwrap();
    assert!(!m.actions.contains(&"dash".to_owned()));
    let happy_dash = files
        .iter()
        .copied()
        .find(|&i| {
            let l = ws.file_info(i).unwrap().labels;
            l["action"] == "dash" && l["person"] == "happy"
        })
        .unwrap();
    let out = ws.new_action(&[happy_dash]).expect("a new action");
    assert_eq!(
        out.motions
            .iter()
            .map(|m| m.person.as_str())
            .collect::<Vec<_>>(),
        m.people.iter().map(String::as_str).collect::<Vec<_>>()
    );
    for p in &out.motions {
        let real = files
            .iter()
            .copied()
            .find(|&i| {
                let l = ws.file_info(i).unwrap().labels;
                l["action"] == "dash" && l["person"] == p.person
            })
            .unwrap();
        let e = ws.compare(p.id, real).unwrap().mpjpe;
        assert!(e.is_finite() && e < 30.0, "{}'s dash: {e} cm", p.person);
    }

    // A blend at t = 0 is person a, at t = 1 person b: blend(a, b, 0) = blend(b, a, 1).
    let ab = ws.blend("old", "active", 0.0).unwrap();
    let ba = ws.blend("active", "old", 1.0).unwrap();
    assert_eq!(ab.motions.len(), m.actions.len());
    assert!(ab.motions.iter().all(|m| m.mirrored.is_none()));
    for (x, y) in ab.motions.iter().zip(&ba.motions) {
        let (px, py) = (ws.motion(x.id).unwrap(), ws.motion(y.id).unwrap());
        let worst = px
            .positions
            .iter()
            .zip(&py.positions)
            .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "{}: blends differ by {worst} cm", x.action);
    }
    assert_eq!(
        ws.blend("old", "nobody", 0.5).unwrap_err(),
        WorkspaceError::NoPerson {
            name: "nobody".into()
        }
    );
}

#[test]
fn the_leave_one_out_grid_is_kept_until_files_or_labels_change() {
    if !have_data() {
        return;
    }
    let (mut ws, mut files) = grid();
    // Second takes of the walk: the noise floor.
    for person in PEOPLE {
        files.push(add_labelled(&mut ws, "walk", person, "002"));
    }
    assert!(Evaluation::from_snapshot(b"no snapshot").is_err());
    let first = ws.leave_one_out_snapshot(&files).expect("a full grid");
    ws.prepare_leave_one_out(&files).unwrap();
    assert_eq!(ws.leave_one_out_snapshot(&files).unwrap(), first);

    // A label edit builds the grid again; undoing it gives the first grid back.
    let old_walk = files[3 * ACTIONS.len()];
    let kept = ws.file_info(old_walk).unwrap().labels;
    let mut renamed = kept.clone();
    renamed.insert("person".into(), "elder".into());
    ws.set_labels(old_walk, renamed).unwrap();
    assert!(
        ws.leave_one_out_snapshot(&files).is_err(),
        "elder has one action: no full grid"
    );
    ws.set_labels(old_walk, kept).unwrap();
    assert_eq!(ws.leave_one_out_snapshot(&files).unwrap(), first);

    let table = ws.leave_one_out(&files, false).expect("the summary table");
    assert_eq!(table.columns.len(), 8);
    assert!(table.rows.iter().all(|r| r.len() == 8));
    assert!(table.rows.iter().any(|r| r[1] == "plain"), "{}", table.text);
    assert!(
        table.rows.iter().any(|r| r[0].contains("noise floor")),
        "{}",
        table.text
    );
    let cases: usize = table
        .rows
        .iter()
        .map(|r| r[2].parse::<usize>().unwrap())
        .sum();
    assert_eq!(table.cases, cases);
    for r in &table.rows {
        let mpjpe: f64 = r[3].parse().unwrap();
        assert!(mpjpe > 0.0 && mpjpe < 60.0, "{r:?}");
    }

    // The same table in parts, computed from the snapshot and merged in any order.
    let evaluation = Evaluation::from_snapshot(&first).unwrap();
    let parts: Vec<Vec<u8>> = (0..3)
        .rev()
        .map(|k| evaluation.part(false, k, 3).unwrap())
        .collect();
    let merged = merge_leave_one_out(&parts, false).unwrap();
    assert_eq!(merged, table);
    assert!(
        merge_leave_one_out(&parts[..2], false).is_err(),
        "a part is missing"
    );
    assert!(merge_leave_one_out::<Vec<u8>>(&[], false).is_err());
    assert!(matches!(
        merge_leave_one_out(&[b"{}".to_vec()], false),
        Err(WorkspaceError::Eval(_))
    ));
}

#[test]
fn a_joint_name_used_twice_is_warned_about_and_the_file_still_loads() {
    if !have_data() {
        return;
    }
    let (name, bytes) = clip("walk", "happy", "001");
    let mut ws = Workspace::new();
    assert_eq!(
        ws.add_file(&name, bytes).unwrap().warnings,
        Vec::<String>::new()
    );
    let text = std::str::from_utf8(bytes).unwrap();
    assert!(
        text.contains("JOINT Toes_R"),
        "the rig names its right toes Toes_R"
    );
    let twice = text.replacen("JOINT Toes_R", "JOINT Toes_L", 1);
    let info = ws.add_file("twice.bvh", twice.as_bytes()).unwrap();
    assert!(info.cycles > 0, "{info:?}");
    assert_eq!(info.warnings.len(), 1, "{:?}", info.warnings);
    assert!(
        info.warnings[0].contains("'Toes_L' is used by 2 joints"),
        "{:?}",
        info.warnings
    );
    assert_eq!(ws.file_info(info.index).unwrap().warnings, info.warnings);
}

#[test]
fn the_identity_curve_measured_a_person_at_a_time_is_the_whole_curve() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    let snapshot = ws.leave_one_out_snapshot(&files).expect("a full grid");
    let whole = Evaluation::from_snapshot(&snapshot)
        .unwrap()
        .identity_choice()
        .unwrap();
    let mut stepped = Evaluation::from_snapshot(&snapshot).unwrap();
    // One step per person (a model of the others each), the choice with the last one.
    for _ in 1..PEOPLE.len() {
        assert!(stepped.identity_step().unwrap().is_none());
    }
    let last = stepped
        .identity_step()
        .unwrap()
        .expect("every person measured");
    assert_eq!(last.curve.len(), whole.curve.len());
    for (a, b) in last.curve.iter().zip(&whole.curve) {
        assert!(
            (a.mpjpe_cm - b.mpjpe_cm).abs() < 1e-9 && (a.nn_pct - b.nn_pct).abs() < 1e-9,
            "{a:?} against {b:?}"
        );
    }
    assert_eq!(last.chosen, whole.chosen);
    assert!(whole.curve.iter().all(|p| p.mpjpe_cm > 0.0));
}

#[test]
fn a_smaller_body_is_the_same_person_at_its_own_size() {
    if !have_data() {
        return;
    }
    // The same walk, and a copy of it with every length × 0.8 (a smaller body moving alike): on
    // the model's reference body both are one style, so each synthesized action of the copy is
    // the original's at 0.8 of its size — poses, pelvis height and stride.
    const S: f64 = 0.8;
    let (mut ws, files) = grid();
    ws.build(&BuildOptions::default(), &files).unwrap();
    let (name, bytes) = clip("walk", NEW_PERSON, "001");
    let small =
        motion_signatures::bvh::write(&transform::scale(&parse_bvh(bytes, None).unwrap(), S));
    let mut synthesize = |name: &str, bytes: &[u8]| {
        let i = ws.add_file(name, bytes).expect("loads").index;
        ws.set_labels(i, labels(&[("person", name), ("action", "walk")]))
            .unwrap();
        let ids: Vec<usize> = ws
            .synthesize_person(&[i], false)
            .expect("synthesizes")
            .motions
            .iter()
            .map(|m| m.id)
            .collect();
        ids.iter()
            .map(|&id| ws.motion(id).unwrap())
            .collect::<Vec<_>>()
    };
    let original = synthesize(&name, bytes);
    let smaller = synthesize("small.bvh", small.as_bytes());
    for (a, b) in original.iter().zip(&smaller) {
        assert_eq!(a.frames, b.frames);
        // Each joint relative to the pelvis's ground point, so travel does not count here.
        let mut error = 0.0;
        for f in 0..a.frames {
            let (pa, pb) = (a.positions[f * 21], b.positions[f * 21]);
            for j in 0..21 {
                let (qa, qb) = (a.positions[f * 21 + j], b.positions[f * 21 + j]);
                let d: f64 = (0..3)
                    .map(|c| {
                        let (ra, rb) = if c == 1 {
                            (qa[c], qb[c])
                        } else {
                            (qa[c] - pa[c], qb[c] - pb[c])
                        };
                        (rb - S * ra).powi(2)
                    })
                    .sum();
                error += d.sqrt() / (21 * a.frames) as f64;
            }
        }
        assert!(
            error < 0.5,
            "{error:.2} cm from the original at 0.8 of its size"
        );
        let stride =
            |p: &motion_signatures::motion::Playback| p.loop_shift[0].hypot(p.loop_shift[2]);
        let ratio = stride(b) / stride(a);
        assert!((ratio - S).abs() < 0.02 * S, "stride ratio {ratio:.3}");
    }
}

#[test]
fn a_new_persons_export_names_the_joints_as_their_rig_and_keeps_their_tempo() {
    use motion_signatures::model::identity::Tempo;
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    ws.build(&BuildOptions::default(), &files).unwrap();
    // The new person's walk with every joint renamed, as real BVH text.
    let (name, bytes) = clip("walk", NEW_PERSON, "001");
    let mut renamed = parse_bvh(bytes, Some(&name)).unwrap();
    for j in &mut renamed.joints {
        j.name = format!("rig:{}", j.name);
    }
    let text = motion_signatures::bvh::write(&renamed);
    let walk = ws
        .add_file("renamed_walk.bvh", text.as_bytes())
        .unwrap()
        .index;
    ws.set_labels(walk, labels(&[("person", NEW_PERSON), ("action", "walk")]))
        .unwrap();
    let (_, mapping) = Motion::from_bvh(&renamed).unwrap();
    let own: Vec<String> = motion_signatures::skeleton::Canonical::ALL
        .iter()
        .map(|&c| mapping.source_name(c).unwrap().to_owned())
        .collect();
    assert!(own.iter().all(|n| n.starts_with("rig:")));
    let out = ws.synthesize_person(&[walk], false).unwrap();
    for m in &out.motions {
        let bvh = parse_bvh(ws.export_bvh(m.id).unwrap().as_bytes(), None).unwrap();
        let names: Vec<&str> = bvh.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, own, "{}", m.action);
    }
    // A blend of two known people is nobody's rig: canonical names.
    let blend = ws.blend("happy", "sad", 0.5).unwrap();
    let bvh = parse_bvh(ws.export_bvh(blend.motions[0].id).unwrap().as_bytes(), None).unwrap();
    assert_eq!(bvh.joints[0].name, "pelvis");

    // The observed walk comes out at its recorded duration by default, not with the model's tempo.
    let walk_id =
        |s: &Synthesized<ActionMotion>| s.motions.iter().find(|m| m.action == "walk").unwrap().id;
    let seconds = ws.file_info(walk).unwrap().cycle_seconds;
    let recorded = seconds.iter().sum::<f64>() / seconds.len() as f64;
    let duration = |ws: &Workspace, id: usize| {
        let p = ws.motion(id).unwrap();
        p.frames as f64 * p.frame_time
    };
    let observed = (duration(&ws, walk_id(&out)) - recorded).abs();
    let model = ws
        .synthesize_person_with(&[walk], false, 0.0, Tempo::Model)
        .unwrap();
    let modelled = (duration(&ws, walk_id(&model)) - recorded).abs();
    assert!(
        observed < 1e-6,
        "{observed} s off the recorded walk's mean cycle"
    );
    assert!(modelled > 1e-3, "the model's walk is {modelled} s off");
}

#[test]
fn a_model_built_again_is_taken_back_and_a_label_change_rebuilds_it() {
    if !have_data() {
        return;
    }
    let (mut ws, files) = grid();
    let default = BuildOptions::default();
    let full = ws.build(&default, &files).unwrap();
    let without: Vec<usize> = files
        .iter()
        .copied()
        .filter(|&i| ws.file_info(i).unwrap().labels["person"] != "old")
        .collect();
    let held_out = ws.build(&default, &without).unwrap();
    assert_eq!(held_out.people.len(), PEOPLE.len() - 1);
    assert_eq!(ws.build(&default, &files).unwrap(), full);
    // Two of happy's files swap actions: the same files make another model.
    let happy: Vec<usize> = files[..2].to_vec();
    let infos: Vec<Labels> = happy
        .iter()
        .map(|&i| ws.file_info(i).unwrap().labels)
        .collect();
    ws.set_labels(happy[0], infos[1].clone()).unwrap();
    ws.set_labels(happy[1], infos[0].clone()).unwrap();
    let swapped = ws.build(&default, &files).unwrap();
    assert_ne!(swapped.person_coords, full.person_coords);
    ws.set_labels(happy[0], infos[0].clone()).unwrap();
    ws.set_labels(happy[1], infos[1].clone()).unwrap();
    assert_eq!(ws.build(&default, &files).unwrap(), full);
    // Other options are another model.
    let plain = ws.build(&options(r#"{"method":"plain"}"#), &files).unwrap();
    assert_eq!(plain.method, "plain");
    assert_eq!(ws.build(&default, &files).unwrap(), full);
}
