//! Connected support of a plane: the largest cluster of its inliers.

use super::voxel::{voxel_key, VoxelTable};

/// The largest connected subset of `points[indices[i]]`, connectivity at scale `radius`.
///
/// The points are binned in cubes of side `radius`; two occupied cubes that touch (of the 26
/// neighbours) are connected, so points closer than `radius` are always in one cluster and
/// points farther than `2√3 · radius` never are directly. Returns the indices of the
/// biggest cluster, increasing; ties go to the cluster met first. Non-finite points and a
/// non-positive radius give an empty result.
pub fn largest_connected_subset(points: &[[f32; 3]], indices: &[usize], radius: f64) -> Vec<usize> {
    if !(radius > 0.0 && radius.is_finite()) {
        return Vec::new();
    }
    let inv = 1.0 / radius;
    let mut table = VoxelTable::with_capacity(indices.len() / 4 + 16);
    let mut cell_of = Vec::with_capacity(indices.len());
    let mut counts: Vec<usize> = Vec::new();
    for &i in indices {
        match voxel_key(&points[i], inv) {
            Some(key) => {
                let s = table.slot(key);
                if s == counts.len() {
                    counts.push(0);
                }
                counts[s] += 1;
                cell_of.push(Some(s));
            }
            None => cell_of.push(None),
        }
    }
    // Union-find over the occupied cells.
    let mut parent: Vec<usize> = (0..counts.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let keys = table.keys().to_vec();
    for (s, key) in keys.iter().enumerate() {
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let nk = [key[0] + dx, key[1] + dy, key[2] + dz];
                    if let Some(t) = table.get(&nk) {
                        let (a, b) = (find(&mut parent, s), find(&mut parent, t));
                        if a != b {
                            parent[a.max(b)] = a.min(b);
                        }
                    }
                }
            }
        }
    }
    let mut sizes = vec![0usize; counts.len()];
    for (s, &count) in counts.iter().enumerate() {
        let r = find(&mut parent, s);
        sizes[r] += count;
    }
    let Some(best) = (0..sizes.len()).max_by(|&a, &b| sizes[a].cmp(&sizes[b]).then(b.cmp(&a))) else {
        return Vec::new();
    };
    let mut out: Vec<usize> = indices
        .iter()
        .zip(&cell_of)
        .filter(|(_, c)| c.is_some_and(|c| find(&mut parent, c) == best))
        .map(|(&i, _)| i)
        .collect();
    out.sort_unstable();
    out
}
