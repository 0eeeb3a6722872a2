//! `mosig eval --data DATASET --new-people DIR`: the model built on DATASET, every person of DIR
//! new to it (see `motion_signatures::eval::newpeople`).

use std::path::{Path, PathBuf};

use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::newpeople::{align_to_model, bones_by_name, new_people_table};
use motion_signatures::eval::{load_clips, EvalData, Loaded};
use motion_signatures::model::Labeller;
use motion_signatures::motion::FeatureScales;

/// Reads every `.bvh` file of `dir` as `(file name, text)`, sorted by name.
pub fn read_folder(dir: &Path) -> Result<Vec<(String, String)>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh")))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            std::fs::read_to_string(p)
                .map(|t| (name, t))
                .map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect()
}

/// Loads the new people of `dir` (the model's actions only, every cycle aligned to the model's
/// templates) as a grid of the actions every one of them has.
pub fn load_new_people(
    dir: &Path,
    labels: &dyn Labeller,
    model: &Loaded,
    model_data: &EvalData,
) -> Result<(Loaded, EvalData), String> {
    let files = read_folder(dir)?;
    let actions: Vec<&str> = model_data.actions.iter().map(String::as_str).collect();
    let mut new = load_clips(
        &files,
        labels,
        &actions,
        "001",
        &CycleOptions::default(),
        FeatureScales::default(),
    )
    .map_err(|e| format!("{}: {e}", dir.display()))?;
    if new.layout != model.layout {
        return Err(format!(
            "{}: the clips' feature layout differs from the model's",
            dir.display()
        ));
    }
    align_to_model(&mut new, model).map_err(|e| format!("{}: {e}", dir.display()))?;
    let people = new.corpus.levels("person");
    let shared: Vec<&str> = actions
        .iter()
        .copied()
        .filter(|a| {
            people.iter().all(|p| {
                new.corpus
                    .find(&[("person", p.as_str()), ("action", a)])
                    .is_some()
            })
        })
        .collect();
    let data = EvalData::from_corpus(&new.corpus, &shared, "001")
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok((new, data))
}

/// Runs the benchmark and prints its table (or JSON).
pub fn run(
    model: &Loaded,
    model_data: &EvalData,
    dir: &Path,
    labels: &dyn Labeller,
    json: bool,
) -> Result<(), String> {
    let (new, data) = load_new_people(dir, labels, model, model_data)?;
    let table = new_people_table(
        model_data,
        &data,
        &model.layout,
        &new.body,
        &bones_by_name(&new),
    )
    .map_err(|e| e.to_string())?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&table).map_err(|e| e.to_string())?
        );
    } else {
        for (f, why) in &new.skipped {
            println!("skipped {f}: {why}");
        }
        println!("{table}");
    }
    Ok(())
}
