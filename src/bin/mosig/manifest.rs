//! `mosig manifest DIR --out WWW_DATA_DIR`: copies the page's default data and writes its manifest.
//!
//! DIR is the Bandai Namco data folder (holding `dataset-1/`) or `dataset-1/` itself. The page's
//! default set is dataset-1's six locomotion contents × fifteen styles, take 001, plus walk take
//! 002 of every style (a real second take, the noise floor). Files are copied only when missing or
//! changed, so re-running is cheap; `manifest.json` lists each file with its labels and carries the
//! data set's credit and license, which the page shows.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::json;

/// The six locomotion contents ("actions"), in the page's column order.
pub use super::eval::DEFAULT_ACTIONS as ACTIONS;

use motion_signatures::eval::BANDAI_STYLES as PEOPLE;

const LICENSE_FILE: &str = "LICENSE-CC-BY-NC-4.0.txt";

const USAGE: &str = "usage: mosig manifest DIR --out WWW_DATA_DIR";

/// One file of the default set with its labels.
struct Entry {
    action: &'static str,
    person: &'static str,
    take: &'static str,
}

impl Entry {
    fn file_name(&self) -> String {
        format!(
            "dataset-1_{}_{}_{}.bvh",
            self.action, self.person, self.take
        )
    }
}

fn default_set() -> Vec<Entry> {
    let mut set: Vec<Entry> = ACTIONS
        .iter()
        .flat_map(|&action| {
            PEOPLE.iter().map(move |&person| Entry {
                action,
                person,
                take: "001",
            })
        })
        .collect();
    set.extend(PEOPLE.iter().map(|&person| Entry {
        action: "walk",
        person,
        take: "002",
    }));
    set
}

/// Returns the folder holding the dataset-1 files: `DIR/dataset-1` or DIR itself.
fn dataset_dir(dir: &Path) -> Result<PathBuf, String> {
    let nested = dir.join("dataset-1");
    if nested.is_dir() {
        return Ok(nested);
    }
    if dir.join(default_set()[0].file_name()).is_file() {
        return Ok(dir.to_path_buf());
    }
    Err(format!(
        "{} holds neither dataset-1/ nor dataset-1_*.bvh files",
        dir.display()
    ))
}

/// Copies `from` to `to` unless `to` already has the same length and is not older.
fn copy_if_changed(from: &Path, to: &Path) -> Result<u64, String> {
    let source = fs::metadata(from).map_err(|e| format!("{}: {e}", from.display()))?;
    if let Ok(target) = fs::metadata(to) {
        let newer = match (source.modified(), target.modified()) {
            (Ok(s), Ok(t)) => s > t,
            _ => true,
        };
        if target.len() == source.len() && !newer {
            return Ok(source.len());
        }
    }
    fs::copy(from, to)
        .map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))
}

/// Runs the subcommand.
pub fn run(args: &[String]) -> Result<(), String> {
    let (dir, out) = match args {
        [dir, flag, out] if flag == "--out" => (PathBuf::from(dir), PathBuf::from(out)),
        [flag, out, dir] if flag == "--out" => (PathBuf::from(dir), PathBuf::from(out)),
        _ => return Err(USAGE.into()),
    };
    let source = dataset_dir(&dir)?;
    fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;

    let mut files = Vec::new();
    let mut missing = Vec::new();
    let mut total_bytes = 0;
    for entry in default_set() {
        let name = entry.file_name();
        let from = source.join(&name);
        if !from.is_file() {
            missing.push(name);
            continue;
        }
        let bytes = copy_if_changed(&from, &out.join(&name))?;
        total_bytes += bytes;
        files.push(json!({
            "file": name,
            "action": entry.action,
            "person": entry.person,
            "take": entry.take,
            "bytes": bytes,
        }));
    }
    if files.is_empty() {
        return Err(format!(
            "no default data files found in {}",
            source.display()
        ));
    }
    // Leave only the listed files behind, so the folder always matches its manifest.
    let listed: Vec<String> = files
        .iter()
        .filter_map(|f| f["file"].as_str().map(str::to_owned))
        .collect();
    if let Ok(entries) = fs::read_dir(&out) {
        for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
            let stale = path.extension().is_some_and(|x| x == "bvh")
                && path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| !listed.iter().any(|l| l == n));
            if stale {
                fs::remove_file(&path)
                    .map_err(|e| format!("cannot remove {}: {e}", path.display()))?;
            }
        }
    }
    for license in [source.join(LICENSE_FILE), dir.join(LICENSE_FILE)] {
        if license.is_file() {
            copy_if_changed(&license, &out.join(LICENSE_FILE))?;
            break;
        }
    }

    let manifest = json!({
        "dataset": "Bandai Namco Research Motion Dataset, dataset-1",
        "credit": "Motion data: Bandai Namco Research Motion Dataset (Kobayashi et al., \"Motion Capture Dataset for Practical Use of AI-based Motion Editing and Stylization\", 2023), CC BY-NC 4.0. Non-commercial use only.",
        "license": "CC BY-NC 4.0",
        "license_url": "https://creativecommons.org/licenses/by-nc/4.0/",
        "source_url": "https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset",
        "labels": "dataset-1_{action}_{person}_{take}.bvh",
        "people": PEOPLE,
        "actions": ACTIONS,
        "default": { "action": "walk", "person": "normal", "take": "001" },
        "files": files,
        "missing": missing,
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| e.to_string())?;
    let path = out.join("manifest.json");
    fs::write(&path, text + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!(
        "{}: {} files ({:.1} MB) from {}{}",
        path.display(),
        listed.len(),
        total_bytes as f64 / 1e6,
        source.display(),
        if missing.is_empty() {
            String::new()
        } else {
            format!("; missing {}", missing.join(", "))
        }
    );
    Ok(())
}
