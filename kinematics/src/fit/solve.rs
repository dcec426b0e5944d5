//! The fit, start to finish: validate, search globally, refine locally, round to the device's
//! steps, re-evaluate, report (with the dynamics of the setting). A [`FitControl`] can stop the search and the refinement early:
//! the rounding and the report then run on the best feasible point found so far.

use std::f64::consts::TAU;
use std::time::Instant;

use super::de;
use super::error::{ClosestSetting, DeviceStep};
use super::model::{Leg, Limits, Model};
use super::profile::{Adjustable, DeviceProfile};
use super::refine;
use super::report;
use super::result::{AtBound, FitResult, OptimizerReport};
use super::rng::SplitMix64;
use super::{FitError, FitRequest};
use crate::control::{FitControl, StopReason};
use crate::mechanism::{CYCLE_POINTS, Dimension, Dyad, DyadCheck, DyadChecks, Sweep};

/// Crank angles on which the chosen setting's constraints are checked before it is returned,
/// and on which the reported margins are found (the search itself sees 100).
const FINE_GRID: usize = 3600;

/// How often the limits are tightened when rounding to the device's steps breaks them.
const TIGHTENINGS: usize = 3;

/// Fits the device to the request's target cycle(s), with no deadline (the work is bounded
/// by the validated request: docs/fit.md).
pub fn fit(request: &FitRequest) -> Result<FitResult, FitError> {
    fit_with(request, &FitControl::default())
}

/// Fits the device to the request's target cycle(s), stopping early when `control` says so:
/// then the best feasible setting found so far is returned, marked in
/// `optimizer.stopped_early` and in the notes, or [`FitError::Stopped`] if there was none.
pub fn fit_with(request: &FitRequest, control: &FitControl) -> Result<FitResult, FitError> {
    let started = Instant::now();
    request.validate()?;
    let segments = request.body.segments()?;
    let profile = &request.profile;
    let optimised: Vec<Adjustable> = profile.optimised().copied().collect();
    let fh = patient_length(profile, Dimension::FH, segments.thigh_mm)?;
    let hm = patient_length(profile, Dimension::HM, segments.shank_mm)?;
    let dims: Vec<Dimension> = optimised.iter().map(|a| a.dimension).collect();

    let mut legs = Vec::with_capacity(request.legs.len());
    for target in &request.legs {
        let base = profile
            .base
            .with_values([(Dimension::FH, fh), (Dimension::HM, hm)])
            .map_err(|source| FitError::Geometry {
                field: "profile.base".into(),
                side: target.side,
                source,
            })?;
        legs.push(Leg::new(
            target.side,
            base,
            dims.clone(),
            to_cycle(&target.hip_flexion_deg),
            to_cycle(&target.knee_flexion_deg),
            target.heel_strike_offset_cycles,
        ));
    }
    let options = &request.options;
    let limits = Limits {
        min_margin_mm: options.min_margin_mm,
        min_transmission_deg: options.min_transmission_deg,
    };
    let (hip_weight, knee_weight) = options.weights.normalised();
    let model = Model::new(legs, hip_weight, knee_weight, limits);
    let bounds: Vec<(f64, f64)> = (0..request.legs.len())
        .flat_map(|_| optimised.iter().map(|a| (a.min_mm, a.last_position())))
        .collect();

    // Global search over the dimensions, with the phase found for each candidate.
    let mut rng = SplitMix64::new(options.seed);
    let seed_point: Vec<f64> = model
        .legs
        .iter()
        .flat_map(|leg| dims.iter().map(|&d| leg.base.get(d)))
        .collect();
    let settings = search_settings(bounds.len(), options.effort);
    let outcome = de::minimize(
        &bounds,
        &[seed_point],
        &settings,
        &mut rng,
        |x| model.profiled(x).0,
        || control.should_stop(),
    );
    let mut evaluations = outcome.evaluations;
    let (best, best_fitness) = outcome.ranked[0].clone();
    if !best_fitness.is_feasible() {
        return Err(match outcome.stopped {
            Some(reason) => FitError::stopped(reason, evaluations),
            None => no_feasible(&model, &best, &limits),
        });
    }
    let (_, phase) = model.profiled(&best);

    // Local refinement of dimensions and phase together. Its constraint penalties are soft, so
    // it runs against limits a little stricter than asked and its answer is judged by the
    // limits asked, on the fine grid. Then rounding; if no device position near the optimum
    // keeps the limits, refine again against stricter ones.
    let mut start = best.clone();
    start.push(phase);
    let start_cost = model.cost(&start).unwrap_or(f64::INFINITY);
    let free: Vec<usize> = (0..=bounds.len()).collect();
    let mut attempt = 0;
    let (continuous, refinement, setting, motor_phase) = loop {
        let strict = model.with_limits(Limits {
            min_margin_mm: limits.min_margin_mm + 0.1 + 0.5 * attempt as f64,
            min_transmission_deg: limits.min_transmission_deg + 0.2 + attempt as f64,
        });
        let refined = refine::refine(&strict, &bounds, &start, &free, control);
        evaluations += refined.evaluations;
        let improves = model.cost(&refined.params).is_some_and(|c| c <= start_cost);
        let continuous = if improves && model.feasible(&refined.params, FINE_GRID) {
            refined.params.clone()
        } else {
            start.clone()
        };
        match round_to_device(&model, &optimised, &bounds, &continuous, control) {
            Ok((setting, phase, evals)) => {
                evaluations += evals;
                break (continuous, refined, setting, phase);
            }
            Err(leg) => {
                attempt += 1;
                if attempt == TIGHTENINGS {
                    return Err(FitError::NoDevicePosition {
                        field: "profile.adjustable".into(),
                        side: model.legs[leg].side,
                        steps: optimised
                            .iter()
                            .map(|a| DeviceStep {
                                dimension: a.dimension,
                                step_mm: a.step_mm,
                            })
                            .collect(),
                    });
                }
            }
        }
    };

    let cycle_time_s = request.cycle_time_s();
    let crank_speed_rad_s = -TAU / cycle_time_s;
    let motor_rpm = 60.0 / cycle_time_s;
    let continuous_rmse_deg = combined_rmse(&model, &continuous);
    // Once the control has said stop it keeps saying so: asked again here, it also catches a
    // stop that came during the rounding's phase refinement.
    let stopped_early: Option<StopReason> = outcome
        .stopped
        .or(refinement.stopped)
        .or_else(|| control.should_stop());
    let optimizer = OptimizerReport {
        seed: options.seed,
        method: "differential evolution (current-to-pbest/1/bin) with the phase profiled, then Levenberg-Marquardt, then rounding to the device's steps".into(),
        evaluations,
        generations: outcome.generations,
        time_ms: 0.0,
        converged: outcome.converged && refinement.converged && stopped_early.is_none(),
        stopped_early,
        local_termination: refinement.termination,
        at_bound: at_bound(&model, &optimised, &setting),
        continuous_rmse_deg,
    };
    let context = report::Context {
        crank_speed_rad_s,
        motor_rpm,
        optimised: &optimised,
        segments: &segments,
        optimizer: &optimizer,
        fine_grid: FINE_GRID,
    };
    let mut sides = Vec::with_capacity(model.legs.len());
    for (k, target) in request.legs.iter().enumerate() {
        let g = model
            .geometry(k, &setting)
            .expect("a rounded setting was checked to assemble");
        let leg = &model.legs[k];
        let leg_phase =
            (motor_phase - TAU * leg.offset + leg.side.crank_offset_rad()).rem_euclid(TAU);
        sides.push(report::leg_report(&context, leg, &g, leg_phase, target)?);
    }
    let dynamics = super::dynamics::of_fit(
        &sides,
        &request.body,
        crank_speed_rad_s,
        motor_rpm,
        profile.motor_limits.as_ref(),
    );
    for s in &mut sides {
        s.notes.extend(dynamics.notes_for(s.side));
    }
    let time_ms = started.elapsed().as_secs_f64() * 1e3;
    let mut optimizer = optimizer;
    optimizer.time_ms = time_ms;
    for s in &mut sides {
        s.optimizer.time_ms = time_ms;
    }
    Ok(FitResult {
        legs: sides,
        body: request.body,
        segments,
        profile: profile.name.clone(),
        cadence_steps_per_min: request.cadence_steps_per_min,
        cycle_time_s,
        crank_speed_rad_s,
        motor_rpm,
        optimizer,
        dynamics: dynamics.dynamics,
        dynamics_unavailable: dynamics.unavailable,
        motor_limits: dynamics.motor_limits,
    })
}

/// The most evaluations the global search may spend, whatever the effort and the number of
/// dimensions: about what effort 50 spends on the default profile (300,000), a few seconds.
const MAX_SEARCH_EVALUATIONS: usize = 400_000;

/// Population and generations grow with the number of dimensions and with `effort`; so does
/// the patience of the stopping rule, so that a search of effort 50 runs far longer than the
/// default instead of stopping where the default does (64 times the evaluations on Winter's
/// cycle: docs/fit.md). The population stops growing at 48 (six dimensions): with every
/// dimension free (12) a population of 48 finds the same setting from every seed as one of
/// 96, in half the evaluations (docs/fit.md). The generations are cut so that population
/// times generations stays within [`MAX_SEARCH_EVALUATIONS`].
fn search_settings(dims: usize, effort: f64) -> de::Settings {
    let scale = effort.sqrt();
    let population = ((8 * dims).clamp(20, 48) as f64 * scale).round() as usize;
    let generations = ((50 * dims).max(200) as f64 * scale).round() as usize;
    de::Settings {
        population,
        max_generations: generations.min(MAX_SEARCH_EVALUATIONS / population.max(1)),
        tolerance: 1e-7,
        patience: (25.0 * effort).round() as usize,
        spread: 1e-2,
        crossover: 0.9,
        pbest_fraction: 0.2,
    }
}

/// FH or HM from the patient; if the profile lists it as adjustable, the nearest position
/// the device has, which must lie in its range.
fn patient_length(
    profile: &DeviceProfile,
    dimension: Dimension,
    value: f64,
) -> Result<f64, FitError> {
    match profile.get(dimension) {
        None => Ok(value),
        Some(a)
            if (a.min_mm - a.step_mm / 2.0..=a.last_position() + a.step_mm / 2.0)
                .contains(&value) =>
        {
            Ok(a.snap(value))
        }
        Some(a) => Err(FitError::SegmentOutsideDevice {
            field: if dimension == Dimension::FH {
                "thigh_mm".into()
            } else {
                "shank_mm".into()
            },
            dimension,
            value_mm: value,
            min_mm: a.min_mm,
            max_mm: a.last_position(),
        }),
    }
}

fn to_cycle(values: &[f64]) -> [f64; CYCLE_POINTS] {
    let mut out = [0.0; CYCLE_POINTS];
    out.copy_from_slice(&values[..CYCLE_POINTS]);
    out
}

/// Rounds each leg's dimensions to the device's positions: of the positions either side of
/// each continuous value, the combination with the lowest cost at the continuous phase that
/// keeps the constraints on the fine grid; then the phase is refined for the rounded setting.
/// Candidates are scored first (101 cycle points each) and checked on the fine grid in order
/// of cost, so only those better than the answer are checked. Fails with the index of a leg
/// that has no such combination.
fn round_to_device(
    model: &Model,
    optimised: &[Adjustable],
    bounds: &[(f64, f64)],
    continuous: &[f64],
    control: &FitControl,
) -> Result<(Vec<f64>, f64, usize), usize> {
    let n = optimised.len();
    let phase = continuous[model.dims()];
    let mut setting = Vec::with_capacity(model.dims());
    let mut evaluations = 0;
    for k in 0..model.legs.len() {
        let leg = &model.legs[k];
        let values = &continuous[k * n..(k + 1) * n];
        let choices: Vec<[f64; 2]> = optimised
            .iter()
            .zip(values)
            .map(|(a, &v)| a.neighbours(v))
            .collect();
        // At most 12 dimensions are optimised (14 less FH and HM), so at most 4,096 candidates.
        let mut scored: Vec<(f64, Vec<f64>, crate::mechanism::Geometry)> = Vec::new();
        for mask in 0..1usize << n {
            // A dimension sitting on a position has one choice: skip the masks that repeat it.
            if choices
                .iter()
                .enumerate()
                .any(|(d, c)| (mask >> d) & 1 == 1 && c[0] == c[1])
            {
                continue;
            }
            let candidate: Vec<f64> = choices
                .iter()
                .enumerate()
                .map(|(d, c)| c[(mask >> d) & 1])
                .collect();
            let Ok(g) = leg
                .base
                .with_values(leg.dims.iter().copied().zip(candidate.iter().copied()))
            else {
                continue;
            };
            evaluations += 1;
            if let Some(cost) = model.leg_cost(k, &g, phase) {
                scored.push((cost, candidate, g));
            }
        }
        // Stable: among equal costs the first candidate in mask order wins.
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        let best = scored
            .into_iter()
            .find(|(_, _, g)| model.feasible_on(k, g, FINE_GRID))
            .ok_or(k)?;
        setting.extend(best.1);
    }
    let mut full = setting.clone();
    full.push(phase);
    let refined = refine::refine(model, bounds, &full, &[model.dims()], control);
    evaluations += refined.evaluations;
    let phase = match (model.cost(&refined.params), model.cost(&full)) {
        (Some(r), Some(s)) if r <= s => refined.params[model.dims()],
        _ => phase,
    };
    Ok((setting, phase, evaluations))
}

/// Combined RMSE of the full parameter vector in plain degrees (unweighted: what a clinician
/// reads), before rounding.
fn combined_rmse(model: &Model, params: &[f64]) -> f64 {
    let plain = Model::new(model.legs.clone(), 1.0, 1.0, model.limits);
    let phase = params[plain.dims()];
    let (sum, count) = (0..plain.legs.len())
        .filter_map(|k| plain.leg_cost(k, &plain.geometry(k, params)?, phase))
        .fold((0.0, 0), |(sum, n), cost| {
            (sum + cost, n + 2 * CYCLE_POINTS)
        });
    (sum / count.max(1) as f64).sqrt()
}

fn at_bound(model: &Model, optimised: &[Adjustable], setting: &[f64]) -> Vec<AtBound> {
    let n = optimised.len();
    let mut out = Vec::new();
    for (k, leg) in model.legs.iter().enumerate() {
        for (a, &v) in optimised.iter().zip(&setting[k * n..(k + 1) * n]) {
            if v <= a.min_mm + 1e-9 || v >= a.last_position() - 1e-9 {
                out.push(AtBound {
                    side: leg.side,
                    dimension: a.dimension,
                });
            }
        }
    }
    out
}

/// The dyad furthest below the limits over the turn.
fn tightest_dyad(turn: &Sweep, limits: &Limits) -> Dyad {
    let shortfall = |check: fn(&DyadChecks) -> DyadCheck| {
        turn.samples
            .iter()
            .map(|s| {
                let c = check(&s.dyads);
                (limits.min_margin_mm - c.margin_mm).max(0.0)
                    + (limits.min_transmission_deg - c.transmission_deg).max(0.0)
            })
            .fold(0.0, f64::max)
    };
    [
        (Dyad::C, shortfall(|d| d.c)),
        (Dyad::G, shortfall(|d| d.g)),
        (Dyad::I, shortfall(|d| d.i)),
    ]
    .into_iter()
    .fold(
        (Dyad::C, -1.0),
        |best, (d, v)| if v > best.1 { (d, v) } else { best },
    )
    .0
}

/// The error for a search that found nothing feasible, naming the leg that cannot be made so
/// and what the best setting found reaches instead.
fn no_feasible(model: &Model, best: &[f64], limits: &Limits) -> FitError {
    let leg = (0..model.legs.len())
        .find(|&k| {
            model
                .geometry(k, best)
                .is_none_or(|g| !model.feasible_on(k, &g, 100))
        })
        .unwrap_or(0);
    let side = model.legs[leg].side;
    let (field, closest) = match model.geometry(leg, best) {
        None => ("profile.adjustable", ClosestSetting::NoLinkage),
        Some(g) => match g.sweep(side, FINE_GRID, -1.0) {
            Ok(turn) => {
                let tightest = tightest_dyad(&turn, limits);
                // The limit the closest setting misses by more (degrees and mm compared as
                // they are: a degree of transmission and a millimetre of margin are of a size).
                let short_deg = limits.min_transmission_deg - turn.min_transmission_deg();
                let short_mm = limits.min_margin_mm - turn.min_margin_mm();
                let field = if short_deg >= short_mm {
                    "min_transmission_deg"
                } else {
                    "min_margin_mm"
                };
                let closest = ClosestSetting::ShortOfLimits {
                    transmission_deg: turn.min_transmission_deg(),
                    margin_mm: turn.min_margin_mm(),
                    tightest_dyad: tightest,
                };
                (field, closest)
            }
            Err(cause) => (
                "profile.adjustable",
                ClosestSetting::DoesNotAssemble { cause },
            ),
        },
    };
    FitError::NoFeasibleSetting {
        field: field.into(),
        side,
        min_transmission_deg: limits.min_transmission_deg,
        min_margin_mm: limits.min_margin_mm,
        closest,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_global_search_is_bounded_whatever_the_dimensions_and_effort() {
        let (lo, hi) = crate::fit::request::EFFORT_RANGE;
        for dims in 1..=24 {
            for effort in [lo, 1.0, 7.0, hi] {
                let s = search_settings(dims, effort);
                assert!(s.population >= 5, "{dims} {effort}");
                assert!(
                    s.population * (s.max_generations + 1) <= MAX_SEARCH_EVALUATIONS + s.population,
                    "{dims} dimensions, effort {effort}: {s:?}"
                );
            }
        }
        // The default profile's search is as docs/fit.md measures it.
        let s = search_settings(4, 1.0);
        assert_eq!((s.population, s.max_generations), (32, 200));
    }
}
