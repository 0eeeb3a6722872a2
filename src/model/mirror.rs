//! The mirror prior in synthesis: an action whose name says `left` has a mirror-image partner that
//! says `right` (dataset-1's `walk-left` and `walk-right`). A person's motion in one is close to
//! their motion in the other mirrored across the sagittal plane ([`Layout::mirror`]) and brought
//! back in phase: on dataset-1 3.8 cm MPJPE, with the right style nearest for every person, where
//! the best model reaches 6 cm. So an observed action gives its unobserved partner directly (the
//! evaluation's rows "+ mirror", [`crate::eval::Estimator::Mirrored`]).

use crate::motion::Layout;

use super::align::{best_shift, shift_phase};
use super::ModelError;

/// Returns the index of each action's mirror partner: the action whose name has `left` and `right`
/// swapped, when it is another action of the list (`None` for the others, e.g. `walk`).
pub fn mirror_partners(actions: &[String]) -> Vec<Option<usize>> {
    actions
        .iter()
        .enumerate()
        .map(|(a, name)| {
            let swapped = name
                .split('-')
                .map(|w| match w {
                    "left" => "right",
                    "right" => "left",
                    other => other,
                })
                .collect::<Vec<_>>()
                .join("-");
            actions
                .iter()
                .position(|b| *b == swapped)
                .filter(|&b| b != a)
        })
        .collect()
}

/// Replaces each synthesized action (`motions[a]`, one per action of `actions`) that is not
/// observed but whose mirror partner is, by that observation mirrored ([`Layout::mirror`]) and
/// phase-aligned ([`best_shift`]) to `templates[a]` (the action's mean over the known people);
/// returns the replaced actions.
pub fn mirror_prior(
    motions: &mut [Vec<f64>],
    observed: &[(usize, &[f64])],
    actions: &[String],
    templates: &[Vec<f64>],
    layout: &Layout,
) -> Result<Vec<usize>, ModelError> {
    if motions.len() != actions.len() || templates.len() != actions.len() {
        return Err(ModelError::Corpus(format!(
            "the mirror prior needs one motion and one template per action: {} motions, {} \
             templates, {} actions",
            motions.len(),
            templates.len(),
            actions.len()
        )));
    }
    let mut replaced = Vec::new();
    for (a, partner) in mirror_partners(actions).into_iter().enumerate() {
        let seen = |e: usize| observed.iter().find(|(c, _)| *c == e).map(|(_, v)| *v);
        let (None, Some(from)) = (seen(a), partner.and_then(seen)) else {
            continue;
        };
        let mirrored = layout
            .mirror(from)
            .map_err(|e| ModelError::Corpus(format!("the mirror prior: {e}")))?;
        if templates[a].len() != mirrored.len() {
            return Err(ModelError::Dimension {
                what: format!("the template of {}", actions[a]),
                expected: mirrored.len(),
                found: templates[a].len(),
            });
        }
        let shift = best_shift(layout, &mirrored, &templates[a]);
        motions[a] = shift_phase(layout, &mirrored, shift);
        replaced.push(a);
    }
    Ok(replaced)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::FeatureScales;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn partners_swap_left_and_right_words_only() {
        let actions = names(&["walk", "walk-left", "walk-right", "run-left", "leftover"]);
        assert_eq!(
            mirror_partners(&actions),
            vec![None, Some(2), Some(1), None, None]
        );
    }

    #[test]
    fn an_observed_partner_gives_its_mirror_in_the_template_phase() {
        let layout = Layout::new(8, FeatureScales::default());
        let g = layout.len();
        let left: Vec<f64> = (0..g).map(|i| ((i * 7919) % 101) as f64 / 10.0).collect();
        let actions = names(&["walk", "walk-left", "walk-right"]);
        // The template of walk-right is the mirrored walk-left three frames on.
        let template = shift_phase(&layout, &layout.mirror(&left).unwrap(), 3);
        let templates = vec![vec![0.0; g], vec![0.0; g], template.clone()];
        let mut motions = vec![vec![1.0; g]; 3];
        let observed = [(1, left.as_slice())];
        let replaced =
            mirror_prior(&mut motions, &observed, &actions, &templates, &layout).unwrap();
        assert_eq!(replaced, vec![2]);
        assert_eq!(motions[2], template);
        assert_eq!(motions[0], vec![1.0; g], "walk has no partner");
        assert_eq!(
            motions[1],
            vec![1.0; g],
            "an observed action is left to the model"
        );
        // Both partners observed: nothing to replace.
        let both = [(1, left.as_slice()), (2, left.as_slice())];
        let mut again = vec![vec![1.0; g]; 3];
        assert!(
            mirror_prior(&mut again, &both, &actions, &templates, &layout)
                .unwrap()
                .is_empty()
        );
        let short = vec![vec![0.0; 3]; 3];
        let e = mirror_prior(&mut motions, &observed, &actions, &short, &layout).unwrap_err();
        assert!(e.to_string().contains("template of walk-right"), "{e}");
    }
}
