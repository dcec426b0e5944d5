//! Differential evolution: the global search of the fit.
//!
//! The variant is "current-to-pbest/1/bin" (Zhang and Sanderson's JADE without its archive or
//! parameter adaptation): each trial moves from its parent toward one of the best 20 % and
//! along the difference of two random members. It is robust on the few, coupled dimensions of
//! a linkage fit. Constraints follow Deb's rules: a
//! feasible point beats an infeasible one, two infeasible points compare by violation.
//!
//! This module knows nothing of linkages: it minimises any [`Fitness`]-valued function over a
//! box, asking a `stop` callback before every generation whether to give up early.

use std::cmp::Ordering;

use super::rng::SplitMix64;
use crate::control::StopReason;

/// What the search minimises: first the constraint violation (0 when feasible), then the cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fitness {
    pub violation: f64,
    pub cost: f64,
}

impl Fitness {
    pub fn is_feasible(&self) -> bool {
        self.violation == 0.0
    }

    fn better_than(&self, o: &Fitness) -> bool {
        self.compare(o) == Ordering::Less
    }

    fn compare(&self, o: &Fitness) -> Ordering {
        self.violation
            .total_cmp(&o.violation)
            .then(self.cost.total_cmp(&o.cost))
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub population: usize,
    pub max_generations: usize,
    /// Stop once every member is feasible, the best cost has improved by less than
    /// `tolerance` (relative) over `patience` generations, and the worst member's cost is
    /// within `spread` (relative) of the best.
    pub tolerance: f64,
    pub patience: usize,
    pub spread: f64,
    pub crossover: f64,
    pub pbest_fraction: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct Outcome {
    /// The population, best first.
    pub ranked: Vec<(Vec<f64>, Fitness)>,
    pub evaluations: usize,
    pub generations: usize,
    pub converged: bool,
    /// Set when `stop` ended the search before it converged or ran out of generations.
    pub stopped: Option<StopReason>,
}

/// Minimises `fitness` over the box `bounds`, starting from `seeds` (clamped into the box)
/// and random points. `stop` is asked once the first population is evaluated and then before
/// every generation; when it answers, the population so far is returned.
pub(crate) fn minimize(
    bounds: &[(f64, f64)],
    seeds: &[Vec<f64>],
    settings: &Settings,
    rng: &mut SplitMix64,
    mut fitness: impl FnMut(&[f64]) -> Fitness,
    mut stop: impl FnMut() -> Option<StopReason>,
) -> Outcome {
    let dim = bounds.len();
    let np = settings.population.max(5);
    let mut evaluations = 0;
    let mut eval = |x: &[f64]| {
        evaluations += 1;
        fitness(x)
    };

    if dim == 0 {
        // Nothing to search: the one point there is.
        let only = eval(&[]);
        return Outcome {
            ranked: vec![(Vec::new(), only)],
            evaluations,
            generations: 0,
            converged: true,
            stopped: None,
        };
    }
    let mut pop: Vec<Vec<f64>> = seeds
        .iter()
        .take(np)
        .map(|s| {
            s.iter()
                .zip(bounds)
                .map(|(&v, &(lo, hi))| v.clamp(lo, hi))
                .collect()
        })
        .collect();
    while pop.len() < np {
        pop.push(
            bounds
                .iter()
                .map(|&(lo, hi)| lo + (hi - lo) * rng.unit())
                .collect(),
        );
    }
    let mut fit: Vec<Fitness> = pop.iter().map(|x| eval(x)).collect();

    let mut order: Vec<usize> = (0..np).collect();
    let mut history: Vec<f64> = Vec::new();
    let mut generations = 0;
    let mut converged = false;
    let mut stopped = None;
    let mut trial = vec![0.0; dim];
    while generations < settings.max_generations {
        if let Some(reason) = stop() {
            stopped = Some(reason);
            break;
        }
        generations += 1;
        order.sort_by(|&a, &b| fit[a].compare(&fit[b]));
        let top = ((np as f64 * settings.pbest_fraction).ceil() as usize).clamp(1, np);
        // One scale factor per generation, dithered, as in Storn's recommendation.
        let f = 0.5 + 0.4 * rng.unit();
        for i in 0..np {
            let pbest = order[rng.below(top)];
            let r1 = pick_other(rng, np, &[i]);
            let r2 = pick_other(rng, np, &[i, r1]);
            let forced = rng.below(dim);
            for d in 0..dim {
                let x = pop[i][d];
                trial[d] = if d == forced || rng.unit() < settings.crossover {
                    let v = x + f * (pop[pbest][d] - x) + f * (pop[r1][d] - pop[r2][d]);
                    // Out of the box: halfway between the parent and the bound it crossed.
                    let (lo, hi) = bounds[d];
                    if v < lo {
                        0.5 * (x + lo)
                    } else if v > hi {
                        0.5 * (x + hi)
                    } else {
                        v
                    }
                } else {
                    x
                };
            }
            let t = eval(&trial);
            if !fit[i].better_than(&t) {
                pop[i].copy_from_slice(&trial);
                fit[i] = t;
            }
        }
        let best = fit
            .iter()
            .copied()
            .fold(fit[0], |a, b| if b.better_than(&a) { b } else { a });
        // Converged once the whole population is feasible and has gathered: the best has
        // stopped improving and the worst is close behind it. A best that merely stops
        // improving while the rest of the population is still infeasible or scattered is a
        // search that has not found its way yet, not one that has finished.
        if fit.iter().all(Fitness::is_feasible) {
            history.push(best.cost);
            let worst = fit.iter().map(|f| f.cost).fold(best.cost, f64::max);
            let scale = best.cost.abs().max(1e-12);
            let gathered = worst - best.cost <= settings.spread * scale;
            let stalled = history.len() > settings.patience && {
                let then = history[history.len() - 1 - settings.patience];
                then - best.cost <= settings.tolerance * scale
            };
            if gathered && stalled {
                converged = true;
                break;
            }
        } else {
            history.clear();
        }
    }
    order.sort_by(|&a, &b| fit[a].compare(&fit[b]));
    Outcome {
        ranked: order.iter().map(|&k| (pop[k].clone(), fit[k])).collect(),
        evaluations,
        generations,
        converged,
        stopped,
    }
}

fn pick_other(rng: &mut SplitMix64, n: usize, not: &[usize]) -> usize {
    loop {
        let k = rng.below(n);
        if !not.contains(&k) {
            return k;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            population: 30,
            max_generations: 400,
            tolerance: 1e-10,
            patience: 30,
            spread: 1e-6,
            crossover: 0.9,
            pbest_fraction: 0.2,
        }
    }

    fn never() -> Option<StopReason> {
        None
    }

    fn rosenbrock(x: &[f64]) -> Fitness {
        Fitness {
            violation: 0.0,
            cost: (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2),
        }
    }

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_valley() {
        let bounds = [(-2.0, 2.0), (-1.0, 3.0)];
        let out = minimize(
            &bounds,
            &[],
            &settings(),
            &mut SplitMix64::new(1),
            rosenbrock,
            never,
        );
        let (best, f) = &out.ranked[0];
        assert!(f.cost < 1e-8, "{f:?} at {best:?}");
        assert!((best[0] - 1.0).abs() < 1e-3 && (best[1] - 1.0).abs() < 1e-3);
    }

    #[test]
    fn prefers_feasible_points_and_is_deterministic_per_seed() {
        // Minimise x + y subject to x² + y² >= 1 in the positive quadrant: optimum at the arc.
        let bounds = [(0.0, 2.0), (0.0, 2.0)];
        let run = |seed| {
            minimize(
                &bounds,
                &[],
                &settings(),
                &mut SplitMix64::new(seed),
                |x| Fitness {
                    violation: (1.0 - (x[0] * x[0] + x[1] * x[1])).max(0.0),
                    cost: x[0] + x[1],
                },
                never,
            )
        };
        let out = run(3);
        let (best, f) = &out.ranked[0];
        assert!(f.is_feasible());
        assert!((f.cost - 1.0).abs() < 1e-4, "{f:?} at {best:?}");
        assert_eq!(run(3).ranked[0].0, out.ranked[0].0);
    }

    #[test]
    fn a_stop_ends_the_search_before_the_next_generation_with_the_best_so_far() {
        let bounds = [(-2.0, 2.0), (-1.0, 3.0)];
        let mut asked = 0;
        let out = minimize(
            &bounds,
            &[vec![0.5, 0.5]],
            &settings(),
            &mut SplitMix64::new(1),
            rosenbrock,
            || {
                asked += 1;
                (asked > 3).then_some(StopReason::TimeLimit)
            },
        );
        // Asked before generations 1, 2, 3 (answered no) and 4 (yes): three generations of
        // 30 trials after the first 30 members.
        assert_eq!(out.stopped, Some(StopReason::TimeLimit));
        assert_eq!((out.generations, out.evaluations), (3, 4 * 30));
        assert!(!out.converged);
        // The best so far is at least as good as the seed it started from.
        assert!(out.ranked[0].1.cost <= rosenbrock(&[0.5, 0.5]).cost);
        let at_once = minimize(
            &bounds,
            &[],
            &settings(),
            &mut SplitMix64::new(1),
            rosenbrock,
            || Some(StopReason::Cancelled),
        );
        assert_eq!((at_once.generations, at_once.evaluations), (0, 30));
        assert_eq!(at_once.stopped, Some(StopReason::Cancelled));
    }
}
