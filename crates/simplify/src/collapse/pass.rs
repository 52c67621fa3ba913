//! The run, pass by pass (the outline is `collapse`'s): proposals gathered and sorted,
//! then applied cheapest first; a refused one's alternatives are tried, and one that a
//! neighbour's collapse lifted is put back at its new cost.

use std::cmp::Reverse;

use super::{Engine, Outcome, Proposal, Settings, NO_PROPOSAL};
use crate::classify::BORDER;
use crate::weld::NONE;
use crate::{Refusals, Stop};

/// When a vertex's cheapest collapse is refused, this many of its next cheapest are
/// tried. Refusals come in runs (a fan whose every collapse would flip), so trying all
/// of a high-valence vertex's neighbours costs much and rarely finds one.
const MAX_TRIES: usize = 8;

/// A pass stops once proposals cost more than this times the cost of the proposal at
/// which the pass's goal would be met if none were locked (meshoptimizer's factor): with
/// about a third of proposals locked by earlier ones, the goal's cost is reached early.
const PASS_ERROR_FACTOR: f32 = 1.0;

/// With [`Settings::steady_passes`], the farthest a pass's goal ranks among the
/// proposals, as a fraction of the live triangles (so that a pass aims at removing about a
/// fifth of them). Along a run to nothing, the error at each triangle count is then
/// about what a run to that count reaches: bunny at 50 % and 10 %, `compare` 0.048 and
/// 0.204 % of the diagonal against 0.050 and 0.176 % (without: 0.31 and 0.63 %); 0.05
/// and 0.2 planned fzk_haus's and koupelna's levels the same.
pub(super) const STEADY_PASS_RANK: f64 = 0.1;

/// Fewest proposals that [`Engine::sort_proposals`] radix-sorts.
const RADIX_SORT_MIN: usize = 4096;

impl Engine {
    /// Collapses until the target is met, the error bound is hit or nothing may collapse.
    /// `input_indices` are the indices of the mesh the topology was welded from.
    /// `progress` hears, after every pass, the fraction of the triangles to remove that
    /// are gone.
    pub(crate) fn run(
        mut self,
        settings: &Settings,
        input_indices: &[u32],
        progress: &mut dyn FnMut(f32),
    ) -> Outcome {
        let input_triangles = self.live_triangles;
        let to_remove = input_triangles
            .saturating_sub(settings.target_triangles)
            .max(1);
        let max_key = settings.max_cost * self.feature_weight.max(self.inner_feature_weight);
        let n = self.topo.position.len() as u32;
        let mut first_pass = true;
        // A pass that did nothing is run once more *relaxed*: refused proposals try
        // every alternative up to the error bound, not only the cheap ones.
        let mut relaxed = false;
        let stop = loop {
            if self.live_triangles <= settings.target_triangles {
                break Stop::TargetReached;
            }
            if !first_pass {
                self.rebuild_fans();
                self.reclassify_unbordered();
            }
            first_pass = false;
            self.proposals.clear();
            if relaxed {
                self.refused.fill(false);
            }
            for x in 0..n {
                if self.refused[x as usize] {
                    continue;
                }
                self.refresh(x);
                let p = self.cached[x as usize];
                if p.to != NONE {
                    self.proposals.push(p);
                }
            }
            self.sort_proposals();

            let goal = self.live_triangles - settings.target_triangles;
            // Each collapse removes about two triangles.
            let mut goal_rank = goal / 2;
            if settings.steady_passes {
                goal_rank = goal_rank.min((STEADY_PASS_RANK * self.live_triangles as f64) as usize);
            }
            let pass_limit = if !relaxed && goal_rank < self.proposals.len() {
                PASS_ERROR_FACTOR * self.proposals[goal_rank].key
            } else {
                f32::INFINITY
            };
            let start_triangles = self.live_triangles;
            self.bound_hit = false;
            self.refusals = Refusals::default();
            let mut next = 0;
            self.deferred.clear();
            loop {
                if self.live_triangles <= settings.target_triangles {
                    break;
                }
                let from_sorted = self.proposals.get(next).copied();
                let from_deferred =
                    self.deferred
                        .peek()
                        .map(|&Reverse((key, from, to, raw))| Proposal {
                            key: f32::from_bits(key),
                            raw: f32::from_bits(raw),
                            from,
                            to,
                        });
                let p = match (from_sorted, from_deferred) {
                    (Some(s), Some(d)) if d.key < s.key => {
                        self.deferred.pop();
                        d
                    }
                    (Some(s), _) => {
                        next += 1;
                        s
                    }
                    (None, Some(d)) => {
                        self.deferred.pop();
                        d
                    }
                    (None, None) => break,
                };
                if p.key > max_key {
                    self.bound_hit = true;
                    break;
                }
                // meshoptimizer's rule: free collapses (no dearer than one already done)
                // always go on; a pass that has done a sixth of its goal may stop.
                if p.key > pass_limit
                    && p.key > self.max_key_done
                    && (start_triangles - self.live_triangles) * 6 > goal
                {
                    break;
                }
                let (x, y) = (p.from, p.to);
                if self.locked[x as usize] {
                    continue;
                }
                if self.locked[y as usize] {
                    continue;
                }
                // Both endpoints are unlocked, so the proposal's cost is still exact.
                let (key, raw) = (p.key, p.raw);
                let mut invalid = false;
                if raw > settings.max_cost {
                    self.bound_hit = true;
                } else if let Some(shared) = self.valid(x, y) {
                    self.commit(x, y, key, raw, shared);
                    continue;
                } else {
                    invalid = true;
                }
                let found = self.try_alternatives(
                    x,
                    y,
                    key,
                    pass_limit.max(self.max_key_done).min(max_key),
                    settings.max_cost,
                    if relaxed { usize::MAX } else { MAX_TRIES },
                );
                if invalid && !found {
                    self.refused[x as usize] = true;
                }
            }
            progress(((input_triangles - self.live_triangles) as f32 / to_remove as f32).min(1.0));
            let done = start_triangles != self.live_triangles;
            self.end_pass();
            if !done && !relaxed {
                relaxed = true;
                continue;
            }
            relaxed = false;
            if !done {
                break if self.bound_hit {
                    Stop::ErrorBound
                } else {
                    Stop::NoValidCollapse
                };
            }
        };
        self.reseat(input_indices);
        self.compact();
        Outcome {
            refused: if stop == Stop::TargetReached {
                Refusals::default()
            } else {
                self.refusals
            },
            moved: if self.optimal {
                self.position
                    .iter()
                    .zip(&self.origin)
                    .map(|(&p, &o)| (p != o).then_some(p))
                    .collect()
            } else {
                Vec::new()
            },
            log: self.log,
            topology: self.topo,
            max_cost: self.max_cost_done,
            stop,
        }
    }

    /// Tries x's other neighbours after its proposal to `refused` was refused: the
    /// cheapest valid one is applied now if it costs no more than `key`, else deferred.
    fn try_alternatives(
        &mut self,
        x: u32,
        refused: u32,
        key: f32,
        limit: f32,
        max_cost: f32,
        tries: usize,
    ) -> bool {
        self.alternatives.clear();
        let px = self.position[x as usize];
        let border = self.flags[x as usize] & BORDER != 0;
        for i in 0..self.fans.of(x).len() {
            let e = self.fans.of(x)[i];
            let Some((a, b)) = self.live_others(e) else {
                continue;
            };
            for y in [a, b] {
                if y == refused
                    || self.locked[y as usize]
                    || (border && !self.boundary_edge(self.fans.of(x), y))
                {
                    continue;
                }
                let (k, raw) = self.cost(x, y);
                if raw <= max_cost && k <= limit {
                    let length = px.distance_squared(self.position[y as usize]);
                    self.alternatives.push((k, length, y, raw));
                }
            }
        }
        self.alternatives.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        self.alternatives.dedup_by_key(|&mut (_, _, y, _)| y);
        for i in 0..self.alternatives.len().min(tries) {
            let (k, _, y, raw) = self.alternatives[i];
            if k <= key {
                if let Some(shared) = self.valid(x, y) {
                    self.commit(x, y, k, raw, shared);
                    return true;
                }
            } else {
                // Checked again when its turn comes; the neighbourhood may change.
                self.deferred
                    .push(Reverse((k.to_bits(), x, y, raw.to_bits())));
                return true;
            }
        }
        false
    }

    /// Puts off the collapse of x onto y that [`Engine::valid`] just accepted if its lift
    /// (measured there, on the faces as they are now) exceeds its raw cost: the
    /// neighbourhood changed since x proposed it, or it is an alternative, costed
    /// without the lift. It is re-ranked at the cost of its lift (and x's cached proposal
    /// with it), so a collapse never goes ahead of its turn — or, if that cost is over
    /// the error bound, not put back in this pass at all. (Put back, it came up over the
    /// bound, and x's alternatives, costed without their lift, offered the one refused
    /// before it: beetle under `--max-error 0.01` went round two such collapses forever.)
    pub(super) fn defer_if_lifted(&mut self, x: u32, y: u32, key: f32, raw: f32) -> bool {
        let lifted = self.with_lift(x, y, self.placed, raw, self.lift);
        if lifted <= raw {
            return false;
        }
        let k = self.key(x, lifted);
        if k <= key {
            return false;
        }
        self.cached[x as usize] = Proposal {
            key: k,
            raw: lifted,
            from: x,
            to: y,
        };
        if lifted > self.max_cost {
            self.bound_hit = true;
        } else {
            self.deferred
                .push(Reverse((k.to_bits(), x, y, lifted.to_bits())));
        }
        true
    }

    /// Sorts `proposals` by key, ties in vertex order (the order they were gathered in):
    /// an LSD radix sort on the f32 bits of the keys, 11 bits a digit, moving the
    /// proposals themselves so that the pass then reads them in order. Below
    /// [`RADIX_SORT_MIN`] proposals the radix sort's fixed cost (three 2048-entry
    /// histograms a pass) outweighs a comparison sort's.
    fn sort_proposals(&mut self) {
        #[inline]
        fn bits(p: &Proposal) -> u32 {
            p.key.to_bits()
        }
        let count = self.proposals.len();
        if count < RADIX_SORT_MIN {
            // Non-negative f32 keys order as their bits.
            self.proposals.sort_unstable_by_key(|p| (bits(p), p.from));
            return;
        }
        let mut histogram = [[0u32; 2048]; 3];
        for p in &self.proposals {
            let k = bits(p);
            histogram[0][(k & 2047) as usize] += 1;
            histogram[1][((k >> 11) & 2047) as usize] += 1;
            histogram[2][(k >> 22) as usize] += 1;
        }
        self.sorted.clear();
        self.sorted.resize(count, NO_PROPOSAL);
        for (digit, counts) in histogram.iter_mut().enumerate() {
            let shift = 11 * digit;
            // A digit shared by every key sorts nothing.
            if counts.iter().any(|&n| n as usize == count) {
                continue;
            }
            let mut sum = 0;
            for n in counts.iter_mut() {
                let here = *n;
                *n = sum;
                sum += here;
            }
            for p in &self.proposals {
                let d = ((bits(p) >> shift) & 2047) as usize;
                self.sorted[counts[d] as usize] = *p;
                counts[d] += 1;
            }
            std::mem::swap(&mut self.proposals, &mut self.sorted);
        }
    }
}
