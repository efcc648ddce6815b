//! Association scored after a run, when the observations' true identities come from outside
//! the log (a simulator that matches scan lines and corners to its walls through the true pose).
//!
//! Each map landmark takes the identity that most of the scored observations it was built from
//! carry (the one that created it and every one paired with it; a tie goes to the earliest).
//! Then, in the run's order, with the counts of [`AssociationStats`]:
//!
//! ```text
//! correct:   paired with a landmark of the observation's identity
//! wrong:     paired with a landmark of another identity (or clutter paired with anything)
//! missed:    its true feature already has a landmark, and it was left unpaired or created a
//!            duplicate
//! precision = correct / (correct + wrong),   recall = correct / (correct + missed)
//! ```
//!
//! These are the rules of [`AssociationScorer`](super::association_stats::AssociationScorer), which scores
//! observations with true ids as the run goes; only the landmarks' identities differ (the
//! majority here, the creator there).

use super::association_stats::AssociationStats;
use super::step::StepReport;
use std::collections::HashMap;

/// Scores `reports` (one per SLAM step) against `truth[k][i]`: `Some(identity, or None for
/// clutter)` for the `i`-th observation of step `k` when it is scored, `None` when it is not.
/// Steps or observations missing from `truth` are not scored.
pub fn score_by_majority(reports: &[StepReport], truth: &[Vec<Option<Option<u64>>>]) -> AssociationStats {
    let scored = || {
        reports.iter().zip(truth).flat_map(|(r, t)| {
            t.iter().enumerate().filter_map(move |(i, t)| Some((r, i, (*t)?, r.pairing.get(i).copied().flatten())))
        })
    };
    // Votes per map landmark, in the order they were cast.
    let mut votes: HashMap<u64, Vec<(Option<u64>, usize)>> = HashMap::new();
    for (_, _, t, m) in scored() {
        let Some(m) = m else { continue };
        let v = votes.entry(m).or_default();
        match v.iter_mut().find(|(id, _)| *id == t) {
            Some(e) => e.1 += 1,
            None => v.push((t, 1)),
        }
    }
    let identity: HashMap<u64, Option<u64>> = votes
        .iter()
        .map(|(m, v)| {
            let best =
                v.iter().fold(
                    None::<&(Option<u64>, usize)>,
                    |b, e| if b.is_some_and(|b| b.1 >= e.1) { b } else { Some(e) },
                );
            (*m, best.and_then(|b| b.0))
        })
        .collect();
    let mut stats = AssociationStats::default();
    // True id → landmarks of that identity in the map now.
    let mut mapped: HashMap<u64, usize> = HashMap::new();
    for (k, r) in reports.iter().enumerate() {
        for (i, t) in truth.get(k).into_iter().flatten().enumerate() {
            let Some(t) = *t else { continue };
            let is_mapped = t.is_some_and(|id| mapped.get(&id).copied().unwrap_or(0) > 0);
            let created = r.created.get(i).copied().unwrap_or(false);
            match r.pairing.get(i).copied().flatten() {
                Some(m) if created => {
                    if is_mapped {
                        stats.missed += 1;
                        stats.duplicates += 1;
                    }
                    if let Some(Some(id)) = identity.get(&m) {
                        *mapped.entry(*id).or_insert(0) += 1;
                    }
                }
                Some(m) => {
                    if t.is_some() && identity.get(&m).copied().flatten() == t {
                        stats.correct += 1;
                    } else {
                        stats.wrong += 1;
                    }
                }
                None => stats.missed += usize::from(is_mapped),
            }
        }
        for m in &r.removed {
            if let Some(Some(id)) = identity.get(m) {
                if let Some(c) = mapped.get_mut(id) {
                    *c = c.saturating_sub(1);
                }
            }
        }
    }
    stats.true_landmarks_mapped = mapped.values().filter(|&&c| c > 0).count();
    stats
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(pairing: Vec<Option<u64>>, created: Vec<bool>, removed: Vec<u64>) -> StepReport {
        StepReport { pairing, created, removed, ..Default::default() }
    }

    #[test]
    fn landmarks_take_the_majority_identity_and_each_pairing_is_judged_by_it() {
        // Step 1: wall 7 creates map 0, clutter creates map 1, one observation is not scored.
        // Step 2: walls 8, 8, 7 → map 0. Step 3: wall 8 → map 0, wall 8 unpaired, wall 8
        // creates map 2, clutter → map 1, wall 8 → map 1; map 1 is removed.
        // Map 0 is wall 8 by majority (3 votes to 2), although wall 7 created it; map 1 is clutter.
        let reports = vec![
            report(vec![Some(0), Some(1), Some(5)], vec![true, true, true], vec![]),
            report(vec![Some(0), Some(0), Some(0)], vec![false; 3], vec![]),
            report(vec![Some(0), None, Some(2), Some(1), Some(1)], vec![false, false, true, false, false], vec![1]),
        ];
        let t = |v: &[Option<u64>]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
        let mut truth =
            vec![t(&[Some(7), None]), t(&[Some(8), Some(8), Some(7)]), t(&[Some(8), Some(8), Some(8), None, Some(8)])];
        truth[0].push(None);
        let s = score_by_majority(&reports, &truth);
        // Correct: the three 8s paired with map 0. Wrong: the 7 paired with map 0, clutter paired
        // with map 1, the 8 paired with map 1. Missed: the unpaired 8 and the duplicate 8.
        assert_eq!(s, AssociationStats { correct: 3, wrong: 3, missed: 2, duplicates: 1, true_landmarks_mapped: 1 });
        assert_eq!(s.precision(), Some(0.5));
        assert_eq!(s.recall(), Some(0.6));
        // Pairings shuffled onto other landmarks are no longer correct.
        let mut shuffled = reports.clone();
        shuffled[1].pairing = vec![Some(1), Some(0), Some(0)];
        let sh = score_by_majority(&shuffled, &truth);
        assert_eq!((sh.correct, sh.wrong), (1, 5), "{sh:?}");
        assert_eq!(score_by_majority(&reports, &[]), AssociationStats::default());
    }
}
