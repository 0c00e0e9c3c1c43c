//! Issue 3 acceptance: the three strike-point strategies (fixed-height plane, virtual plane,
//! Su's two-stage fuzzy decision) on the real ball states (`data/deepmind/`, CC-BY 4.0),
//! compared by Su's criteria: distance from the optimal region, required paddle speed and
//! angle changes, time left; and the behaviour of Su's tables 3-5 (the fixed plane is met
//! late for low bounces, early for high ones).
//!
//! `cargo test --release --test strategies -- --nocapture` prints the table of
//! `docs/strike.md`.

use pingpong::core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use pingpong::core::control::PoseReach;
use pingpong::core::frames::table_to_robot;
use pingpong::core::math::Vec2;
use pingpong::core::robot::GantryLimits;
use pingpong::core::strike::{
    LandingTarget, ReachCheck, Robot, SelectParams, Strategy, StrategyKind, Strike, StrikeError,
    select_strike,
};
use pingpong::sim::states::load_states;
use std::collections::BTreeMap;

/// The virtual plane of the comparison, Y_M (m): where the balls that reach the travel box
/// are in it most often (`docs/strike.md`).
const PLANE_Y_M: f64 = 0.2;

/// A ball that reaches the workspace: after its robot-half bounce, the 5 ms rollout passes
/// through the travel box before a second bounce or the floor. Returns the vertical
/// velocity right after the bounce.
fn reaches_workspace(
    s: &BallState<f64>,
    model: &BallModel<f64>,
    l: &GantryLimits<f64>,
) -> Option<f64> {
    let opts = RolloutOptions::default()
        .with_dt_s(0.005)
        .with_max_steps(600);
    let rollout = Rollout::new(*s, 0.0, model, opts).ok()?;
    let mut vz_after = None;
    for sample in rollout {
        match (sample.event, vz_after) {
            (Some(Event::Bounce { before, after, .. }), None) if before.pos.y < 0.0 => {
                vz_after = Some(after.vel.z);
                continue;
            }
            (Some(_), Some(_)) => return None,
            (Some(e), None) if e.is_terminal() => return None,
            _ => {}
        }
        if let Some(vz) = vz_after {
            let p = table_to_robot(&sample.state.pos);
            if l.x().contains(p.x, 0.0) && l.y().contains(p.y, 0.0) && l.z().contains(p.z, 0.0) {
                return Some(vz);
            }
        }
    }
    None
}

#[derive(Default)]
struct Stats {
    tried: usize,
    region_m: Vec<f64>,
    region_v: Vec<f64>,
    region_n: Vec<f64>,
    paddle_speed: Vec<f64>,
    paddle_vy: Vec<f64>,
    yaw_deg: Vec<f64>,
    pitch_deg: Vec<f64>,
    time_left_ms: Vec<f64>,
    after_bounce_ms: Vec<f64>,
    along_m: Vec<f64>,
    y_m: Vec<f64>,
    z_m: Vec<f64>,
    refusals: BTreeMap<&'static str, usize>,
}

impl Stats {
    fn add(&mut self, s: &Strike<f64>, t_bounce: f64, home: &[f64; 5]) {
        let p = s.pos_robot_m();
        self.region_m.push(s.region.position_distance_m);
        self.region_v.push(s.region.velocity_distance_mps);
        self.region_n.push(s.region.normalized_distance);
        self.paddle_speed.push(s.paddle.velocity.norm());
        self.paddle_vy.push(s.paddle.velocity.y);
        self.yaw_deg
            .push((s.paddle.yaw_rad - home[3]).abs().to_degrees());
        self.pitch_deg
            .push((s.paddle.pitch_rad - home[4]).abs().to_degrees());
        self.time_left_ms.push(s.time_left_s * 1e3);
        self.after_bounce_ms.push((s.t_s - t_bounce) * 1e3);
        self.along_m.push(s.along_m);
        self.y_m.push(p.y);
        self.z_m.push(p.z);
    }

    fn refuse(&mut self, e: StrikeError) {
        let why = match e {
            StrikeError::InvalidInput(w)
            | StrikeError::Infeasible(w)
            | StrikeError::NotConverged(w) => w,
            _ => "other",
        };
        *self.refusals.entry(why).or_default() += 1;
    }

    fn rate(&self) -> f64 {
        100.0 * self.region_m.len() as f64 / self.tried.max(1) as f64
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn strategies() -> [Strategy<f64>; 3] {
    [
        Strategy::fixed_height(),
        Strategy::VirtualPlane { y_m: PLANE_Y_M },
        Strategy::default(),
    ]
}

#[test]
fn strategies_on_real_states() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data/deepmind/");
    let model = BallModel::<f64>::default();
    let limits = GantryLimits::<f64>::default();
    let robot = Robot::at_home(limits);
    let target = LandingTarget::new(Vec2::new(0.0, 0.9), 5.0);
    let params = SelectParams::<f64>::default();
    let bound_only = params.with_reach(ReachCheck::Bound);

    // (strategy, planner?) → stats; the same per data set and per bounce class.
    let mut all: BTreeMap<(usize, bool), Stats> = BTreeMap::new();
    let mut by_set: BTreeMap<(&str, usize), Stats> = BTreeMap::new();
    let mut by_bounce: BTreeMap<(&str, usize), Stats> = BTreeMap::new();
    // Stage 1 of the fuzzy decision: the winner's region distance and the mean over the
    // feasible candidates it was chosen from.
    let mut stage1_best = Vec::new();
    // Per ball where both return a strike: (fixed-height, fuzzy) region distances.
    let mut paired: Vec<(f64, f64)> = Vec::new();
    let mut stage1_all = Vec::new();
    let mut balls = 0;
    let mut in_workspace = 0;
    let mut workspace: Vec<(&str, BallState<f64>, f64)> = Vec::new();
    for (name, file) in [
        ("rallies", "rallies-1000.json"),
        ("serves", "serves-300.json"),
    ] {
        let states = load_states(format!("{dir}{file}")).expect("real states");
        for s in &states {
            balls += 1;
            if let Some(vz) = reaches_workspace(&s.state, &model, &limits) {
                in_workspace += 1;
                workspace.push((name, s.state, vz));
            }
        }
    }
    // Bounce classes by the vertical velocity after the robot-half bounce: terciles.
    let mut vz: Vec<f64> = workspace.iter().map(|w| w.2).collect();
    vz.sort_by(|a, b| a.total_cmp(b));
    let (lo_vz, hi_vz) = (vz[vz.len() / 3], vz[2 * vz.len() / 3]);
    let class = |v: f64| {
        if v < lo_vz {
            "low"
        } else if v > hi_vz {
            "high"
        } else {
            "mid"
        }
    };

    // Debug builds (`cargo test --workspace`) instantiate the generic core in this crate
    // without optimisation: they take every third ball; `--release` takes all (the table of
    // docs/strike.md).
    let stride = if cfg!(debug_assertions) { 3 } else { 1 };
    for (set, state, vz_after) in workspace.iter().step_by(stride) {
        let mut dist = [None; 3];
        for (k, strategy) in strategies().iter().enumerate() {
            for (planner, p) in [(true, &params), (false, &bound_only)] {
                let st = all.entry((k, planner)).or_default();
                st.tried += 1;
                let r = select_strike(strategy, state, 0.0, &model, &robot, &target, p, &PoseReach);
                match &r {
                    Ok(c) => st.add(&c.strike, c.tables.bounce.t_s, &robot.home),
                    Err(e) => st.refuse(*e),
                }
                if planner {
                    dist[k] = r.as_ref().ok().map(|c| c.strike.region.normalized_distance);
                }
                if let (Ok(c), true, Some(j)) = (
                    &r,
                    planner,
                    r.as_ref().ok().and_then(|c| c.tables.stage1_best),
                ) {
                    let rows = c.tables.stage1.as_slice();
                    let fed: Vec<f64> = rows
                        .iter()
                        .filter(|row| row.distance.is_some())
                        .map(|row| row.region.normalized_distance)
                        .collect();
                    stage1_best.push(rows[j].region.normalized_distance);
                    stage1_all.push(mean(&fed));
                }
                if planner {
                    for st in [
                        by_set.entry((*set, k)).or_default(),
                        by_bounce.entry((class(*vz_after), k)).or_default(),
                    ] {
                        st.tried += 1;
                        if let Ok(c) = &r {
                            st.add(&c.strike, c.tables.bounce.t_s, &robot.home);
                        }
                    }
                }
            }
        }
        if let [Some(f), _, Some(z)] = dist {
            paired.push((f, z));
        }
    }
    // The virtual plane's Y_M, swept (release builds only: it is slow unoptimised).
    let mut sweep = Vec::new();
    if stride == 1 {
        for y_m in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8] {
            let plane = Strategy::VirtualPlane { y_m };
            let ok = workspace
                .iter()
                .filter(|(_, s, _)| {
                    select_strike(&plane, s, 0.0, &model, &robot, &target, &params, &PoseReach)
                        .is_ok()
                })
                .count();
            sweep.push((y_m, 100.0 * ok as f64 / workspace.len() as f64));
        }
    }

    let names = |k: usize| strategies()[k].kind().name();
    if stride > 1 {
        println!("\n(debug build: every {stride}-th ball of the workspace)");
    }
    println!(
        "\n{balls} real states (1000 rallies, 300 serves), {in_workspace} reach the travel box after \
         the robot-half bounce; robot at home (0, 0.3, 0.3) m, target (0, 0.9) m in T at 5 m/s, \
         exact outgoing velocity, MPI racket (ε 0.78), Su's optimal region mapped into M, \
         virtual plane Y_M = {PLANE_Y_M} m.\n"
    );
    println!(
        "| strategy | reachable (planner) | reachable (bound only) | region distance, widths, mean / median | \
         position dist., mm | velocity dist., m/s | paddle speed, m/s | V_y, m/s | abs ΔS, ° | abs ΔP, ° | \
         time left mean / median, ms | after the bounce, ms | Y_M, m | Z, m |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for k in 0..3 {
        let s = &all[&(k, true)];
        let b = &all[&(k, false)];
        println!(
            "| {} | {:.1} % | {:.1} % | {:.2} / {:.2} | {:.0} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.0} / {:.0} | {:.0} | {:.3} | {:.3} |",
            names(k),
            s.rate(),
            b.rate(),
            mean(&s.region_n),
            median(&s.region_n),
            1e3 * mean(&s.region_m),
            mean(&s.region_v),
            mean(&s.paddle_speed),
            mean(&s.paddle_vy),
            mean(&s.yaw_deg),
            mean(&s.pitch_deg),
            mean(&s.time_left_ms),
            median(&s.time_left_ms),
            mean(&s.after_bounce_ms),
            mean(&s.y_m),
            mean(&s.z_m),
        );
    }
    println!("\nBy data set (planner on): reachable, region distance (widths) mean");
    println!("| strategy | rallies | serves |");
    println!("|---|---|---|");
    for k in 0..3 {
        let r = &by_set[&("rallies", k)];
        let s = &by_set[&("serves", k)];
        println!(
            "| {} | {:.1} % ({} of {}), {:.2} | {:.1} % ({} of {}), {:.2} |",
            names(k),
            r.rate(),
            r.region_m.len(),
            r.tried,
            mean(&r.region_n),
            s.rate(),
            s.region_m.len(),
            s.tried,
            mean(&s.region_n),
        );
    }
    println!(
        "\nBy bounce (Su tables 3-5; terciles of v_z after the bounce: low < {lo_vz:.2} m/s < mid < \
         {hi_vz:.2} m/s < high): mean Y_M (m) / Z (m) / along the path from the bounce (m) / \
         time after the bounce (ms) / region distance (widths) / paddle speed (m/s)"
    );
    println!("| bounce | fixed-height | virtual-plane | fuzzy |");
    println!("|---|---|---|---|");
    for c in ["low", "mid", "high"] {
        let cell = |k: usize| {
            let s = &by_bounce[&(c, k)];
            format!(
                "{:.3} / {:.3} / {:.3} / {:.0} / {:.2} / {:.2}",
                mean(&s.y_m),
                mean(&s.z_m),
                mean(&s.along_m),
                mean(&s.after_bounce_ms),
                mean(&s.region_n),
                mean(&s.paddle_speed)
            )
        };
        println!("| {c} | {} | {} | {} |", cell(0), cell(1), cell(2));
    }
    println!(
        "\nFuzzy stage 1: the winner's region distance {:.2} widths (mean) against {:.2} for the \
         feasible candidates it was chosen from; the winner is at most the mean for {:.1} % of the balls.",
        mean(&stage1_best),
        mean(&stage1_all),
        100.0
            * stage1_best
                .iter()
                .zip(&stage1_all)
                .filter(|(b, a)| b <= a)
                .count() as f64
            / stage1_best.len().max(1) as f64
    );
    println!(
        "\nPaired, the {} balls both fixed-height and fuzzy strike: region distance (widths) mean \
         fixed-height {:.2}, fuzzy {:.2}; fuzzy nearer for {:.1} % of them.",
        paired.len(),
        mean(&paired.iter().map(|p| p.0).collect::<Vec<_>>()),
        mean(&paired.iter().map(|p| p.1).collect::<Vec<_>>()),
        100.0 * paired.iter().filter(|p| p.1 <= p.0).count() as f64 / paired.len().max(1) as f64
    );
    if !sweep.is_empty() {
        let cells: Vec<String> = sweep
            .iter()
            .map(|(y, r)| format!("{y:.1} m: {r:.1} %"))
            .collect();
        println!(
            "\nVirtual plane, reachable (planner) by its Y_M: {}",
            cells.join(", ")
        );
    }
    println!("\nWhy points were refused (planner on):");
    for k in 0..3 {
        let s = &all[&(k, true)];
        let mut v: Vec<_> = s.refusals.iter().collect();
        v.sort_by(|a, b| b.1.cmp(a.1));
        println!("- {}: {:?}", names(k), v);
    }

    // ---- What must hold (it could fail).
    assert!(
        in_workspace > balls / 2,
        "{in_workspace} of {balls} reach the workspace"
    );
    let fixed = &all[&(0, true)];
    let plane = &all[&(1, true)];
    let fuzzy = &all[&(2, true)];
    // Each strategy returns a planner-checked point for most of the balls that reach the box,
    // the fuzzy decision for the most.
    assert!(fixed.rate() >= 70.0, "fixed height {:.1} %", fixed.rate());
    assert!(plane.rate() >= 55.0, "virtual plane {:.1} %", plane.rate());
    assert!(fuzzy.rate() >= 80.0, "fuzzy {:.1} %", fuzzy.rate());
    assert!(fuzzy.rate() >= fixed.rate() && fuzzy.rate() >= plane.rate());
    // With the bound alone (no run-up or follow-through check) nearly every such ball is
    // reachable by the fuzzy decision.
    assert!(all[&(2, false)].rate() >= 95.0);
    // Stage 1 does its job: its winner is nearer the optimal region than the candidates it
    // was chosen from, on average and for most balls.
    assert!(mean(&stage1_best) < mean(&stage1_all));
    let better = stage1_best
        .iter()
        .zip(&stage1_all)
        .filter(|(b, a)| b <= a)
        .count();
    assert!(
        better * 10 >= stage1_best.len() * 7,
        "{better} of {}",
        stage1_best.len()
    );
    // The fuzzy points are nearer Su's region than the virtual plane's (which ignores it).
    // NOT asserted, because it does not hold on these balls with Su's region: "fuzzy nearer
    // than the fixed plane" (the fixed plane z = 0.22 m is the region's floor P_z,min; see
    // docs/strike.md).
    assert!(mean(&fuzzy.region_n) <= mean(&plane.region_n));
    // Su tables 3-5: the fixed plane is met late (long after the bounce, near the end line)
    // for low bounces and early for high ones.
    let (fl, fh) = (&by_bounce[&("low", 0)], &by_bounce[&("high", 0)]);
    assert!(
        mean(&fl.along_m) > mean(&fh.along_m),
        "fixed: low-bounce points are not later"
    );
    assert!(
        mean(&fh.after_bounce_ms) < mean(&fl.after_bounce_ms),
        "fixed: high-bounce points are not earlier"
    );
    assert_eq!(StrategyKind::Fuzzy, strategies()[2].kind());
}
