//! Data association scored against true identities (a simulator's, or a data set's given
//! association), which the associator itself never reads.
//!
//! Each map landmark takes the true id of the observation that created it. Then, for every
//! observation with a true id (or known to be clutter, `None`):
//!
//! ```text
//! correct:   paired with a landmark created by the same true id
//! wrong:     paired with a landmark of another true id (or clutter paired with anything)
//! missed:    its true landmark is in the map, and it was left unpaired or created a duplicate
//! precision = correct / (correct + wrong),   recall = correct / (correct + missed)
//! ```

use super::step::StepReport;
use std::collections::HashMap;

/// Association counts against the true ids.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AssociationStats {
    /// Pairings with the landmark of the same true id.
    pub correct: usize,
    /// Pairings with another landmark.
    pub wrong: usize,
    /// Observations of mapped true landmarks left unpaired or creating a duplicate.
    pub missed: usize,
    /// Landmarks created for a true landmark that the map already held.
    pub duplicates: usize,
    /// Distinct true ids that have a landmark at the end.
    pub true_landmarks_mapped: usize,
}

impl AssociationStats {
    /// `correct / (correct + wrong)`, or `None` without pairings.
    pub fn precision(&self) -> Option<f64> {
        let n = self.correct + self.wrong;
        (n > 0).then(|| self.correct as f64 / n as f64)
    }

    /// `correct / (correct + missed)`, or `None` without observations of mapped landmarks.
    pub fn recall(&self) -> Option<f64> {
        let n = self.correct + self.missed;
        (n > 0).then(|| self.correct as f64 / n as f64)
    }
}

/// Keeps the true id of every map landmark and scores each step.
#[derive(Debug, Clone, Default)]
pub struct AssociationScorer {
    /// Map id → the true id of the observation that created it.
    creator: HashMap<u64, Option<u64>>,
    /// True id → number of map landmarks created by it and still in the map.
    mapped: HashMap<u64, usize>,
    /// The counts so far.
    pub stats: AssociationStats,
}

impl AssociationScorer {
    /// Scores one step: `truth[i]` is `Some(true id or None for clutter)` for an observation
    /// that is scored, `None` for one that is not (e.g. a scan feature).
    pub fn score(&mut self, report: &StepReport, truth: &[Option<Option<u64>>]) {
        for (i, t) in truth.iter().enumerate() {
            let Some(t) = *t else { continue };
            let is_mapped = t.is_some_and(|id| self.mapped.get(&id).copied().unwrap_or(0) > 0);
            match (report.pairing.get(i).copied().flatten(), report.created.get(i).copied().unwrap_or(false)) {
                (Some(m), true) => {
                    if is_mapped {
                        self.stats.missed += 1;
                        self.stats.duplicates += 1;
                    }
                    self.creator.insert(m, t);
                    if let Some(id) = t {
                        *self.mapped.entry(id).or_insert(0) += 1;
                    }
                }
                (Some(m), false) => {
                    if t.is_some() && self.creator.get(&m).copied().flatten() == t {
                        self.stats.correct += 1;
                    } else {
                        self.stats.wrong += 1;
                    }
                }
                (None, _) => {
                    if is_mapped {
                        self.stats.missed += 1;
                    }
                }
            }
        }
        for m in &report.removed {
            if let Some(Some(id)) = self.creator.remove(m) {
                if let Some(c) = self.mapped.get_mut(&id) {
                    *c = c.saturating_sub(1);
                }
            }
        }
        self.stats.true_landmarks_mapped = self.mapped.values().filter(|&&c| c > 0).count();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairings_duplicates_misses_and_clutter_are_counted_against_the_true_ids() {
        let mut s = AssociationScorer::default();
        // Step 1: true 7 creates map 0, clutter creates map 1, a scan line is not scored.
        let r1 = StepReport { pairing: vec![Some(0), Some(1), Some(2)], created: vec![true; 3], ..Default::default() };
        s.score(&r1, &[Some(Some(7)), Some(None), None]);
        assert_eq!(s.stats, AssociationStats { true_landmarks_mapped: 1, ..Default::default() });
        // Step 2: 7 → map 0 (correct), 8 → map 0 (wrong), 7 again unpaired (missed), 7 creates a
        // duplicate (missed), clutter → map 1 (wrong); map 1 is removed.
        let r2 = StepReport {
            pairing: vec![Some(0), Some(0), None, Some(3), Some(1)],
            created: vec![false, false, false, true, false],
            removed: vec![1],
            ..Default::default()
        };
        s.score(&r2, &[Some(Some(7)), Some(Some(8)), Some(Some(7)), Some(Some(7)), Some(None)]);
        assert_eq!(
            s.stats,
            AssociationStats { correct: 1, wrong: 2, missed: 2, duplicates: 1, true_landmarks_mapped: 1 }
        );
        assert_eq!(s.stats.precision(), Some(1.0 / 3.0));
        assert_eq!(s.stats.recall(), Some(1.0 / 3.0));
        assert_eq!(AssociationStats::default().precision(), None);
    }
}
