//! Helpers shared by the integration tests.
#![allow(dead_code, clippy::needless_range_loop)]

use threedflow::flow::{
    Control, Levels, Merge, PolyMesh, Session, SessionBuilder, Summary, Weights,
};

/// Builds a session from in-memory snapshots.
pub fn session_of(snaps: &[PolyMesh]) -> Session {
    let mut b = SessionBuilder::new();
    for (i, m) in snaps.iter().enumerate() {
        b.push(&format!("{i:04}.obj"), m, None)
            .expect("valid snapshot");
    }
    b.finish().expect("non-empty")
}

/// Summarizes with the default weights.
pub fn summarize(s: &Session) -> Summary {
    Summary::compute(s, Weights::default(), &mut Control::quiet()).expect("summary")
}

/// ALGORITHM.md §11: two 4×4 grids, six edits raising one vertex each.
pub fn spec_example() -> Vec<PolyMesh> {
    let raise = [
        (0usize, 1usize, 1usize),
        (0, 2, 1),
        (1, 1, 1),
        (0, 2, 2),
        (1, 2, 1),
        (1, 2, 2),
    ];
    let mut z = [[[0.0f32; 5]; 5]; 2];
    let mut out = Vec::new();
    for step in 0..=raise.len() {
        if step > 0 {
            let (g, i, j) = raise[step - 1];
            z[g][i][j] += 0.3;
        }
        let mut m = PolyMesh::default();
        for g in 0..2 {
            let x0 = if g == 0 { 0.0f32 } else { 3.0 };
            let base = m.positions.len() as u32;
            for i in 0..5 {
                for j in 0..5 {
                    m.positions
                        .push([x0 + i as f32 / 4.0, j as f32 / 4.0, z[g][i][j]]);
                }
            }
            let id = |i: u32, j: u32| base + i * 5 + j;
            for i in 0..4 {
                for j in 0..4 {
                    m.push_face(&[id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
        }
        out.push(m);
    }
    out
}

/// Replays a level (a list of tree nodes) from empty, checking that every deletion hits
/// a live instance, and returns the final live multiset of face ids (sorted).
pub fn replay_level(s: &Session, sum: &Summary, level: &[u32]) -> Result<Vec<u32>, String> {
    let mut live = vec![false; s.num_instances()];
    for &node in level {
        for &d in sum.levels.deltas(node) {
            for &i in s.added(d as usize) {
                if live[i as usize] {
                    return Err(format!("instance {i} added twice"));
                }
                live[i as usize] = true;
            }
            for &i in s.deleted(d as usize) {
                if !live[i as usize] {
                    return Err(format!("delta {d} deletes instance {i}, which is not live"));
                }
                live[i as usize] = false;
            }
        }
    }
    let mut faces: Vec<u32> = (0..s.num_instances() as u32)
        .filter(|&i| live[i as usize])
        .map(|i| s.face_of(i))
        .collect();
    faces.sort_unstable();
    Ok(faces)
}

/// The original deltas of each step of level `k`, each sorted.
pub fn level_groups(sum: &Summary, k: usize) -> Vec<Vec<u32>> {
    sum.levels
        .level(k)
        .iter()
        .map(|&t| {
            let mut d = sum.levels.deltas(t).to_vec();
            d.sort_unstable();
            d
        })
        .collect()
}

/// The levels of `n` snapshots merged last to first: level k holds k−1 single snapshots
/// and one step with the rest.
pub fn chain(n: u32) -> Levels {
    let merges: Vec<Merge> = (0..n - 1)
        .rev()
        .map(|i| Merge {
            first: i,
            second: i + 1,
            cost: 0.0,
            terms: [0.0; 4],
        })
        .collect();
    Levels::new(n as usize, &merges)
}
