//! The accuracy/cost report: what each numerical option buys in accuracy and costs in time.
//!
//! Sweeps three benchmark cases of `shellsph_validation` (the Sze 3.1 cantilever at Pmax, the
//! SSSS plate under uniform load and the Scordelis–Lo roof). Every series is a resolution
//! series (at least four levels): one for the defaults and one for each alternative value
//! of each option dimension of [`DIMENSIONS`], the other options held at their defaults
//! (one-at-a-time variation, not a full factorial). Every run is a child process of this
//! binary (`accuracy_cost --single <json>`), so that the peak memory (VmHWM) is per run,
//! and a diverging or panicking configuration is recorded, not fatal.
//!
//! Writes `docs/accuracy.md` and `docs/img/accuracy_<case>.svg` (plotters) after every
//! finished run, and the raw results as JSON lines to
//! `target/accuracy_cost/runs-<mode>.jsonl`.
//!
//! ```text
//! cargo run --release --features plot --example accuracy_cost              # full sweep
//! cargo run --release --features plot --example accuracy_cost -- --quick   # a few minutes
//! cargo run --release --features plot --example accuracy_cost -- --check   # CI: Sze 3.1 at
//!     its coarsest level, the defaults and three alternatives, every code path (child
//!     processes, report, plots) into target/accuracy_cost/check/; exits 1 unless every
//!     run is ok
//! options: --jobs N (parallel child processes, default 2), --time wall (compare wall
//! times instead of CPU times), --plan (list the runs and exit), --from FILE (rewrite the
//! report from saved results without running), --resume (keep the finished runs of the
//! mode's results file and run only the missing ones)
//! ```
//!
//! Adding an option dimension is one entry in [`DIMENSIONS`]: its name, how to show its
//! value, and the alternatives as functions that modify the default [`CaseOptions`], e.g.
//! a gradient-correction choice
//!
//! ```text
//! Dimension {
//!     name: "gradient correction",
//!     show: |o| format!("{:?}", o.params.correction),
//!     alternatives: &[|o, _| { o.params.correction = Correction::Quadratic; true }],
//! },
//! ```
//!
//! (field and variant names for illustration); a new alternative of an existing dimension
//! (say exact through-thickness integration next to the Gauss rules) is one more function
//! in its `alternatives`. Saved results name the dimension and the alternative's index, so
//! append alternatives at the end of their list to keep old results files readable.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use plotters::prelude::*;
use serde_json::{Value, json};
use shellsph::prelude::*;
use shellsph::solve::{Relaxation, StaticSolver};
use shellsph::sph::GradientCorrection;
use shellsph_validation::{self as cases, CaseOptions};

/// Sets one alternative value of a dimension on default options for the named case;
/// returns `false` where the alternative does not apply to that case.
type Apply = fn(&mut CaseOptions, &str) -> bool;

/// One option dimension of the sweep.
struct Dimension {
    /// Name in the report.
    name: &'static str,
    /// The dimension's value in a set of options, as shown in the report.
    show: fn(&CaseOptions) -> String,
    /// The alternatives to the default value.
    alternatives: &'static [Apply],
}

/// The option dimensions, each varied one at a time around the defaults.
const DIMENSIONS: &[Dimension] = &[
    Dimension {
        name: "kernel",
        show: |o| format!("{:?}", o.params.kernel),
        alternatives: &[|o, _| {
            o.params.kernel = KernelKind::CubicSpline;
            true
        }],
    },
    Dimension {
        name: "h/dp",
        show: |o| format!("h/dp {}", o.params.h_over_dp),
        alternatives: &[
            |o, _| {
                o.params.h_over_dp = 1.1;
                true
            },
            |o, _| {
                o.params.h_over_dp = 1.5;
                true
            },
            |o, _| {
                o.params.h_over_dp = 2.0;
                true
            },
        ],
    },
    Dimension {
        name: "gradient correction",
        show: |o| format!("{:?}", o.params.gradient),
        alternatives: &[|o, _| {
            o.params.gradient = GradientCorrection::Quadratic;
            true
        }],
    },
    Dimension {
        name: "integration consistency",
        show: |o| if o.params.consistency { "on" } else { "off" }.into(),
        alternatives: &[|o, _| {
            o.params.consistency = false;
            true
        }],
    },
    Dimension {
        name: "through-thickness integration",
        show: |o| match o.params.gauss_points {
            0 => "exact (closed form)".into(),
            n => format!("{n} GP"),
        },
        alternatives: &[
            |o, _| {
                o.params.gauss_points = 2;
                true
            },
            |o, _| {
                o.params.gauss_points = 3;
                true
            },
            |o, _| {
                o.params.gauss_points = 5;
                true
            },
        ],
    },
    Dimension {
        name: "rotary-inertia scaling (DR)",
        show: |o| {
            if o.quasi_static.balance_rotary_inertia {
                "rot. inertia scaled".into()
            } else {
                "rot. inertia physical".into()
            }
        },
        alternatives: &[|o, _| {
            o.quasi_static.balance_rotary_inertia = false;
            true
        }],
    },
    Dimension {
        name: "time-step safety",
        show: |o| format!("safety {}", o.params.time_step_safety),
        alternatives: &[
            |o, _| {
                o.params.time_step_safety = 0.3;
                true
            },
            |o, _| {
                o.params.time_step_safety = 0.8;
                true
            },
        ],
    },
    Dimension {
        name: "hourglass c_hg",
        show: |o| format!("c_hg {}", o.params.hourglass),
        alternatives: &[
            |o, _| {
                o.params.hourglass = 0.0;
                true
            },
            |o, _| {
                o.params.hourglass = 0.05;
                true
            },
            |o, _| {
                o.params.hourglass = 0.5;
                true
            },
        ],
    },
    Dimension {
        name: "membrane strain gradient",
        show: |o| {
            (if o.params.strain_gradient {
                "strain gradient on"
            } else {
                "strain gradient off"
            })
            .to_string()
        },
        alternatives: &[|o, _| {
            o.params.strain_gradient = true;
            true
        }],
    },
    Dimension {
        name: "transverse-shear stabilisation α",
        show: |o| format!("α {}", o.params.shear_stabilisation),
        alternatives: &[
            |o, _| {
                o.params.shear_stabilisation = 0.0;
                true
            },
            |o, _| {
                o.params.shear_stabilisation = 0.1;
                true
            },
        ],
    },
    Dimension {
        name: "symmetry edges",
        show: |o| format!("{:?}", o.params.boundary_symmetry),
        alternatives: &[|o, case| {
            o.params.boundary_symmetry = BoundarySymmetry::Condition;
            ONE_PART_OF_A_SYMMETRIC_WHOLE.contains(&case)
        }],
    },
    Dimension {
        name: "static solver",
        show: |o| format!("{:?}", o.quasi_static.solver),
        alternatives: &[|o, _| {
            o.quasi_static.solver = StaticSolver::Newton;
            true
        }],
    },
    Dimension {
        name: "relaxation",
        show: |o| match (
            o.quasi_static.relaxation,
            o.quasi_static.measured_critical_step,
        ) {
            (Relaxation::Viscous { coefficient }, _) => format!("viscous DR c = {coefficient:.3}"),
            (r, true) => format!("{r:?} (measured dt_crit)"),
            (r, false) => format!("{r:?} (estimated dt_crit)"),
        },
        alternatives: &[
            |o, case| match omega1(case) {
                Some(w) => {
                    o.quasi_static.relaxation = Relaxation::Viscous {
                        coefficient: 2.0 * w,
                    };
                    true
                }
                None => false,
            },
            |o, _| {
                o.quasi_static.measured_critical_step = false;
                true
            },
        ],
    },
];

/// The cases of the sweep modelled as one part of a symmetric whole, with symmetry edges
/// given as boundary conditions (the others have none, so the symmetry-edge alternative
/// does not apply to them).
const ONE_PART_OF_A_SYMMETRIC_WHOLE: &[&str] = &["scordelis_lo"];

/// One benchmark case of the sweep and its resolution levels.
struct CaseSpec {
    /// Name in `shellsph_validation::all()`.
    name: &'static str,
    /// Particles at refinement 1 (an estimate `n₁ r²` sets the step budget).
    particles_at_1: f64,
    /// Refinements of every series in the full sweep (coarse to fine).
    levels: &'static [f64],
    /// Finer refinements run for the default options only (full sweep).
    default_extra: &'static [f64],
}

/// The swept cases. The refinement `r` scales the case's validated resolution
/// (`dp = dp₁ / r`).
const CASES: &[CaseSpec] = &[
    CaseSpec {
        name: "sze_3_1_end_shear",
        particles_at_1: 306.0,
        levels: &[0.4, 0.5, 0.625, 0.75, 1.0],
        default_extra: &[1.25],
    },
    CaseSpec {
        name: "plate_ssss_uniform",
        particles_at_1: 1681.0,
        levels: &[0.5, 0.75, 1.0, 1.25, 1.5],
        default_extra: &[1.75, 2.0],
    },
    CaseSpec {
        name: "scordelis_lo",
        particles_at_1: 1551.0,
        levels: &[0.375, 0.5, 0.625, 0.75, 1.0],
        default_extra: &[1.25, 1.5],
    },
];

/// Levels per series in the quick sweep (the coarsest ones); the default series keeps
/// all of [`CaseSpec::levels`].
const QUICK_LEVELS: usize = 2;

/// Step budget per load level, in particle-steps at refinements up to 1 (see
/// [`step_budget`]); a series stops at its first level that exhausts it.
const BUDGET: f64 = 3.0e7;

/// Lowest bending frequency [rad/s] of a case's model (beam or Navier plate formula),
/// used only to set the plain viscous scheme's damping `c = 2 ω₁`.
fn omega1(case: &str) -> Option<f64> {
    match case {
        // strip: L = 10, EI = 100 per unit width, ρ t = 0.1
        "sze_3_1_end_shear" => Some(1.875_f64.powi(2) * (100.0_f64 / (0.1 * 1.0e4)).sqrt()),
        // plate a = 1, E = 1e6, ν = 0.3, t = 0.02, ρ = 1
        "plate_ssss_uniform" => {
            let d = 1.0e6 * 0.02_f64.powi(3) / (12.0 * (1.0 - 0.09));
            Some(2.0 * std::f64::consts::PI.powi(2) * (d / 0.02).sqrt())
        }
        _ => None,
    }
}

/// Steps per load level at refinement `r`: `BUDGET / (n₁ r²)` (about `BUDGET`
/// particle-steps) up to `r = 1`, growing as `r³` beyond it (`BUDGET r / n₁`), since the
/// steps a solve needs grow with the resolution.
fn step_budget(case: &CaseSpec, r: f64) -> u64 {
    let particles = case.particles_at_1 * r * r;
    (BUDGET / particles * r.max(1.0).powi(3))
        .round()
        .max(1000.0) as u64
}

/// The options every run starts from: the library defaults, run serially.
fn base_options(refinement: f64) -> CaseOptions {
    let mut o = CaseOptions::new().refined(refinement);
    o.params.parallelism = Parallelism::Serial;
    o
}

/// A series: the defaults (`None`) or alternative `alt` of dimension `dim`.
type Series = Option<(usize, usize)>;

/// The options of one run, or `None` where the alternative does not apply to the case.
fn options(case: &CaseSpec, series: Series, refinement: f64) -> Option<CaseOptions> {
    let mut o = base_options(refinement);
    if let Some((d, a)) = series
        && !(DIMENSIONS[d].alternatives[a])(&mut o, case.name)
    {
        return None;
    }
    o.quasi_static.max_steps_per_level = step_budget(case, refinement);
    Some(o)
}

/// Series name on a case: "defaults" or "dimension: value".
fn series_name(series: Series, case: usize) -> String {
    match series {
        None => "defaults".into(),
        Some((d, a)) => {
            let mut o = base_options(1.0);
            (DIMENSIONS[d].alternatives[a])(&mut o, CASES[case].name);
            format!("{}: {}", DIMENSIONS[d].name, (DIMENSIONS[d].show)(&o))
        }
    }
}

/// All options of a run, one value per dimension.
fn option_label(o: &CaseOptions) -> String {
    DIMENSIONS
        .iter()
        .map(|d| (d.show)(o))
        .collect::<Vec<_>>()
        .join(" · ")
}

/// One planned run.
#[derive(Clone)]
struct Run {
    case: usize,
    series: Series,
    level: usize,
    refinement: f64,
}

impl Run {
    fn to_json(&self) -> Value {
        json!({"case": CASES[self.case].name, "series": self.series.map(|(d, a)| json!([DIMENSIONS[d].name, a])),
               "level": self.level, "refinement": self.refinement})
    }
    fn from_json(v: &Value) -> Option<Self> {
        let case = CASES
            .iter()
            .position(|c| Some(c.name) == v["case"].as_str())?;
        let series = match &v["series"] {
            Value::Null => None,
            // the dimension by name (or by index, as older results files have it)
            s => {
                let d = match &s[0] {
                    Value::String(name) => DIMENSIONS.iter().position(|d| d.name == name)?,
                    i => i.as_u64()? as usize,
                };
                Some((d, s[1].as_u64()? as usize))
            }
        };
        let (d, a) = series.unwrap_or((0, 0));
        if d >= DIMENSIONS.len() || a >= DIMENSIONS[d].alternatives.len() {
            return None;
        }
        Some(Self {
            case,
            series,
            level: v["level"].as_u64()? as usize,
            refinement: v["refinement"].as_f64()?,
        })
    }
}

/// Where the report and its pictures go: the workspace's `docs` (or, with `--check`, a
/// folder under its `target/`), wherever the example is run from.
static OUT_DIR: OnceLock<String> = OnceLock::new();

fn out_dir() -> String {
    OUT_DIR
        .get()
        .cloned()
        .unwrap_or_else(|| shellsph_validation::workspace_path("docs"))
}

/// The `--check` runs: the first case at its coarsest level of the sweep (refinement 0.4
/// for Sze 3.1; at 0.25 the strip is two particles across and the CSPM matrix singular)
/// with the defaults and the first alternative of the first three dimensions that apply.
fn check_plan() -> Vec<Run> {
    let refinement = CASES[0].levels[0];
    let mut runs = vec![Run {
        case: 0,
        series: None,
        level: 0,
        refinement,
    }];
    for (d, _) in DIMENSIONS.iter().enumerate() {
        if runs.len() == 4 {
            break;
        }
        if options(&CASES[0], Some((d, 0)), refinement).is_some() {
            runs.push(Run {
                case: 0,
                series: Some((d, 0)),
                level: 0,
                refinement,
            });
        }
    }
    runs
}

/// The runs of a sweep, coarsest level first (so that a budget failure is known before
/// the finer levels of its series start).
fn plan(quick: bool) -> Vec<Run> {
    let mut runs = Vec::new();
    for (ci, case) in CASES.iter().enumerate() {
        let mut series: Vec<Series> = vec![None];
        for (d, dim) in DIMENSIONS.iter().enumerate() {
            for a in 0..dim.alternatives.len() {
                if options(case, Some((d, a)), 1.0).is_some() {
                    series.push(Some((d, a)));
                }
            }
        }
        for s in series {
            let mut levels: Vec<f64> = case.levels.to_vec();
            if s.is_none() && !quick {
                levels.extend_from_slice(case.default_extra);
            }
            if s.is_some() && quick {
                levels.truncate(QUICK_LEVELS);
            }
            for (level, &refinement) in levels.iter().enumerate() {
                runs.push(Run {
                    case: ci,
                    series: s,
                    level,
                    refinement,
                });
            }
        }
    }
    runs.sort_by_key(|r| (r.level, r.case));
    runs
}

/// Peak resident set size of this process [kB] (VmHWM).
fn peak_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// CPU time of this process's main thread \[s\]: the first field of /proc/self/schedstat
/// (ns on the CPU), else utime + stime of /proc/self/stat (clock ticks of 10 ms).
fn cpu_s() -> f64 {
    if let Some(ns) = std::fs::read_to_string("/proc/self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
    {
        return ns * 1e-9;
    }
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let rest = s.rsplit_once(')')?.1.to_string();
            let f: Vec<f64> = rest
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            // fields 14 and 15 of stat are the 12th and 13th after the command name
            Some((f.get(11)? + f.get(12)?) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

/// Child: run one configuration, return one JSON object.
fn single(arg: &str) -> Value {
    let v: Value = serde_json::from_str(arg).unwrap_or(Value::Null);
    let Some(run) = Run::from_json(&v) else {
        return json!({"run": v, "status": "bad run description"});
    };
    let spec = &CASES[run.case];
    let Some(case) = cases::all().into_iter().find(|k| k.name == spec.name) else {
        return json!({"run": v, "status": "no such case"});
    };
    let Some(opts) = options(spec, run.series, run.refinement) else {
        return json!({"run": v, "status": "not applicable"});
    };
    let (start, cpu0) = (Instant::now(), cpu_s());
    let result = (case.run)(&opts);
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu_s() - cpu0;
    match result {
        Ok(ms) => {
            // error at the largest load level; steps summed over the load levels
            let last_level = ms
                .iter()
                .filter_map(|m| m.quantity.split('@').nth(1))
                .next_back()
                .map(str::to_string);
            let err = ms
                .iter()
                .filter(|m| {
                    last_level
                        .as_deref()
                        .is_none_or(|l| m.quantity.ends_with(l))
                })
                .map(|m| m.rel_error())
                .fold(0.0, |a: f64, e| if e.abs() > a.abs() { e } else { a });
            let signed = err;
            let err = err.abs();
            let measured: Vec<Value> = ms
                .iter()
                .map(|m| json!({"quantity": m.quantity, "measured": m.measured, "reference": m.reference}))
                .collect();
            let mut levels = BTreeMap::new();
            for m in &ms {
                levels.insert(
                    m.quantity.split('@').nth(1).unwrap_or("").to_string(),
                    m.steps,
                );
            }
            let steps: u64 = levels.values().sum();
            let particles = ms.first().map(|m| m.particles).unwrap_or(0);
            let status = if err.is_finite() {
                "ok"
            } else {
                "non-finite result"
            };
            json!({"run": v, "status": status, "error": err, "signed_error": signed,
                   "measurements": measured, "wall_s": wall, "cpu_s": cpu, "steps": steps,
                   "particles": particles, "peak_kb": peak_kb()})
        }
        Err(e) => {
            let kind = match e {
                ShellError::Diverged { .. } => "diverged",
                ShellError::NotConverged { .. } => "step budget exhausted",
                _ => "failed",
            };
            json!({"run": v, "status": kind, "detail": e.to_string(), "wall_s": wall, "cpu_s": cpu,
                   "peak_kb": peak_kb()})
        }
    }
}

/// Run `run` in a child process of this binary.
fn run_child(exe: &std::path::Path, run: &Run) -> Value {
    let out = Command::new(exe)
        .arg("--single")
        .arg(run.to_json().to_string())
        .output();
    match out {
        Ok(o) => String::from_utf8_lossy(&o.stdout)
            .lines()
            .next_back()
            .and_then(|l| serde_json::from_str::<Value>(l).ok())
            .unwrap_or_else(|| {
                json!({"run": run.to_json(), "status": "child failed",
                       "detail": format!("{}: {}", o.status,
                           String::from_utf8_lossy(&o.stderr).lines().next_back().unwrap_or(""))})
            }),
        Err(e) => json!({"run": run.to_json(), "status": "child failed", "detail": e.to_string()}),
    }
}

/// Whether a coarser level of the same series exhausted its step budget.
fn budget_failed_below(results: &[Value], run: &Run) -> bool {
    results.iter().any(|r| {
        r["status"] == "step budget exhausted"
            && Run::from_json(&r["run"]).is_some_and(|q| {
                q.case == run.case && q.series == run.series && q.level < run.level
            })
    })
}

/// How the report was produced (for its header).
struct Meta {
    quick: bool,
    jobs: usize,
    elapsed: f64,
    planned: usize,
    /// Compare wall times instead of CPU times (`--time wall`).
    wall_clock: bool,
}

impl Meta {
    /// Name of the compared cost, for axis labels and table heads.
    fn time_name(&self) -> &'static str {
        if self.wall_clock {
            "wall time"
        } else {
            "run time"
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|k| args.get(k + 1))
    };
    if let Some(a) = arg("--single") {
        println!("{}", single(a));
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let check = args.iter().any(|a| a == "--check");
    let wall_clock = arg("--time").is_some_and(|t| t == "wall");
    let runs = if check { check_plan() } else { plan(quick) };
    if check {
        let _ = OUT_DIR.set(shellsph_validation::workspace_path(
            "target/accuracy_cost/check",
        ));
    }
    if args.iter().any(|a| a == "--plan") {
        for r in &runs {
            println!(
                "{:20} r = {:5} {}",
                CASES[r.case].name,
                r.refinement,
                series_name(r.series, r.case)
            );
        }
        println!("{} runs", runs.len());
        return;
    }
    if let Some(file) = arg("--from") {
        let text = std::fs::read_to_string(file).expect("read results file");
        let (results, elapsed) = read_results(&text);
        let jobs = text
            .lines()
            .filter_map(|l| serde_json::from_str::<Value>(l).ok())
            .filter_map(|v| v["meta"]["jobs"].as_u64())
            .next_back()
            .unwrap_or(0) as usize;
        let meta = Meta {
            quick,
            jobs,
            elapsed,
            planned: runs.len(),
            wall_clock,
        };
        report(&results, &meta);
        eprintln!("wrote docs/accuracy.md from {file}");
        return;
    }
    let jobs = arg("--jobs")
        .and_then(|j| j.parse::<usize>().ok())
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(2)
        })
        .max(1);
    let exe = std::env::current_exe().expect("own executable");
    let log_dir = shellsph_validation::workspace_path("target/accuracy_cost");
    std::fs::create_dir_all(&log_dir).expect("target/accuracy_cost");
    let log_path = format!(
        "{log_dir}/runs-{}.jsonl",
        if check {
            "check"
        } else if quick {
            "quick"
        } else {
            "full"
        }
    );
    // --resume: keep the finished runs of the results file, run only the missing ones
    let (previous, previous_elapsed) = if args.iter().any(|a| a == "--resume") {
        read_results(&std::fs::read_to_string(&log_path).unwrap_or_default())
    } else {
        (Vec::new(), 0.0)
    };
    let done: std::collections::BTreeSet<String> = previous
        .iter()
        .filter_map(|v| Run::from_json(&v["run"]))
        .map(|r| r.to_json().to_string())
        .collect();
    let log = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(!previous.is_empty())
            .write(true)
            .truncate(previous.is_empty())
            .open(&log_path)
            .expect("results file"),
    );
    let started = Instant::now();
    let queue = Mutex::new(
        runs.iter()
            .cloned()
            .enumerate()
            .filter(|(_, r)| !done.contains(&r.to_json().to_string()))
            .collect::<Vec<_>>(),
    );
    queue.lock().expect("queue").reverse();
    let results: Arc<Mutex<Vec<Value>>> = Arc::new(Mutex::new(previous));
    let planned = runs.len();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let Some((k, run)) = queue.lock().expect("queue").pop() else {
                        break;
                    };
                    let skip = budget_failed_below(&results.lock().expect("results"), &run);
                    let v = if skip {
                        json!({"run": run.to_json(), "status": "skipped",
                               "detail": "a coarser level of this series exhausted its step budget"})
                    } else {
                        run_child(&exe, &run)
                    };
                    eprintln!(
                        "[{:7.1} s] {:3}/{planned} {} r = {} {}: {} {}",
                        started.elapsed().as_secs_f64(),
                        k + 1,
                        CASES[run.case].name,
                        run.refinement,
                        series_name(run.series, run.case),
                        v["status"].as_str().unwrap_or("?"),
                        v["error"]
                            .as_f64()
                            .map(|e| format!("error {:.3} %, {:.1} s", 100.0 * e, v["wall_s"].as_f64().unwrap_or(0.0)))
                            .unwrap_or_default()
                    );
                    let _ = writeln!(log.lock().expect("log"), "{v}");
                    let mut res = results.lock().expect("results");
                    res.push(v);
                    report(
                        &res,
                        &Meta {
                            quick,
                            jobs,
                            elapsed: previous_elapsed + started.elapsed().as_secs_f64(),
                            planned,
                            wall_clock,
                        },
                    );
                }
            });
        }
    });
    let session = started.elapsed().as_secs_f64();
    let elapsed = previous_elapsed + session;
    let _ = writeln!(
        log.lock().expect("log"),
        "{}",
        json!({"meta": {"jobs": jobs, "elapsed_s": session}})
    );
    eprintln!(
        "wrote {}/accuracy.md and {log_path} in {elapsed:.0} s",
        out_dir()
    );
    if check {
        let res = results.lock().expect("results");
        let bad: Vec<&Value> = res.iter().filter(|v| v["status"] != "ok").collect();
        if !bad.is_empty() || res.len() != planned {
            for v in bad {
                eprintln!("not ok: {v}");
            }
            std::process::exit(1);
        }
    }
}

/// The results of a results file and the sum of its sessions' wall times \[s\].
fn read_results(text: &str) -> (Vec<Value>, f64) {
    let mut results = Vec::new();
    let mut elapsed = 0.0;
    for v in text
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
    {
        if v.get("meta").is_some() {
            elapsed += v["meta"]["elapsed_s"].as_f64().unwrap_or(0.0);
        } else {
            results.push(v);
        }
    }
    (results, elapsed)
}

/// One finished run, decoded for the report.
struct Row {
    run: Run,
    status: String,
    detail: String,
    error: f64,
    /// Signed relative error of the quantity with the largest error (NaN in results files
    /// that predate it).
    signed: f64,
    wall: f64,
    cpu: f64,
    /// The cost compared: CPU time, or wall time with `--time wall`.
    time: f64,
    steps: u64,
    particles: u64,
    peak_mb: f64,
}

impl Row {
    fn from(v: &Value, wall_clock: bool) -> Option<Self> {
        let wall = v["wall_s"].as_f64().unwrap_or(f64::NAN);
        let cpu = v["cpu_s"].as_f64().unwrap_or(f64::NAN);
        Some(Self {
            run: Run::from_json(&v["run"])?,
            status: v["status"].as_str().unwrap_or("?").to_string(),
            detail: v["detail"].as_str().unwrap_or("").to_string(),
            error: v["error"].as_f64().unwrap_or(f64::NAN),
            signed: v["signed_error"].as_f64().unwrap_or(f64::NAN),
            wall,
            cpu,
            time: if wall_clock { wall } else { cpu },
            steps: v["steps"].as_u64().unwrap_or(0),
            particles: v["particles"].as_u64().unwrap_or(0),
            peak_mb: v["peak_kb"].as_f64().unwrap_or(f64::NAN) / 1024.0,
        })
    }
    fn ok(&self) -> bool {
        self.status == "ok" && self.error.is_finite() && self.time > 0.0
    }
    fn options(&self) -> CaseOptions {
        options(&CASES[self.run.case], self.run.series, self.run.refinement)
            .unwrap_or_else(|| base_options(self.run.refinement))
    }
}

/// Least-squares slope of log(error) against log(dp), dp ∝ 1/refinement.
fn order(points: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(_, e)| *e > 0.0)
        .map(|(r, e)| ((1.0 / r).ln(), e.ln()))
        .collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The group a series belongs to in the plots: "defaults" or its dimension's name.
fn group(series: Series) -> &'static str {
    series.map_or("defaults", |(d, _)| DIMENSIONS[d].name)
}

/// Distinct marker colours, one per dimension (red is the Pareto front's).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(174, 199, 232),
];

/// Error against run time, log–log, one colour per dimension, Pareto front in red; the
/// legend sits lower left, where no run can be (below and left of the front).
fn plot(
    path: &str,
    title: &str,
    x_desc: &str,
    rows: &[&Row],
    front: &[bool],
) -> std::result::Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let decade = |v: f64, up: bool| {
        let l = v.log10();
        10f64.powf(if up { l.ceil() } else { l.floor() })
    };
    let fold = |f: fn(&Row) -> f64, up: bool| {
        let v = rows.iter().map(|r| f(r)).fold(
            if up { f64::NEG_INFINITY } else { f64::INFINITY },
            if up { f64::max } else { f64::min },
        );
        decade(v, up)
    };
    let (x0, x1) = (fold(|r| r.time, false), fold(|r| r.time, true));
    let (y0, y1) = (
        fold(|r| r.error.max(1e-6), false),
        fold(|r| r.error.max(1e-6), true),
    );
    let x1 = if x1 <= x0 { x0 * 10.0 } else { x1 };
    let y1 = if y1 <= y0 { y0 * 10.0 } else { y1 };
    let root = SVGBackend::new(path, (820, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("relative error [-]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| format!("{v}"))
        .draw()
        .map_err(|x| e(&x))?;
    let mut groups: Vec<&'static str> = vec!["defaults"];
    groups.extend(DIMENSIONS.iter().map(|d| d.name));
    for (k, g) in groups.iter().enumerate() {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| group(r.run.series) == *g)
            .map(|r| (r.time, r.error.max(1e-6)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let colour = if k == 0 {
            BLACK.to_rgba()
        } else {
            COLOURS[(k - 1) % COLOURS.len()].to_rgba()
        };
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, colour.filled())))
            .map_err(|x| e(&x))?
            .label(*g)
            .legend(move |(x, y)| Circle::new((x, y), 4, colour.filled()));
    }
    let mut fp: Vec<(f64, f64)> = rows
        .iter()
        .zip(front)
        .filter(|(_, f)| **f)
        .map(|(r, _)| (r.time, r.error.max(1e-6)))
        .collect();
    fp.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(fp.clone(), RED.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], RED.stroke_width(2)));
    chart
        .draw_series(
            fp.into_iter()
                .map(|p| Circle::new(p, 7, RED.stroke_width(2))),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Quantile `q` of the wall/CPU time ratio of the finished runs longer than 0.5 s.
fn ratio(rows: &[Row], q: f64) -> f64 {
    let mut r: Vec<f64> = rows
        .iter()
        .filter(|r| r.ok() && r.cpu > 0.5)
        .map(|r| r.wall / r.cpu)
        .collect();
    r.sort_by(f64::total_cmp);
    if r.is_empty() {
        return f64::NAN;
    }
    r[((r.len() - 1) as f64 * q).round() as usize]
}

fn fmt_levels(levels: &[f64]) -> String {
    levels
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Write docs/accuracy.md and the SVGs from the results so far.
fn report(results: &[Value], meta: &Meta) {
    std::fs::create_dir_all(format!("{}/img", out_dir())).expect("the report's img folder");
    let rows: Vec<Row> = results
        .iter()
        .filter_map(|v| Row::from(v, meta.wall_clock))
        .collect();
    let mut md = String::new();
    let command = format!(
        "cargo run --release --features plot --example accuracy_cost{}",
        match (meta.quick, meta.wall_clock) {
            (true, true) => " -- --quick --time wall",
            (true, false) => " -- --quick",
            (false, true) => " -- --time wall",
            (false, false) => "",
        }
    );
    let _ = writeln!(md, "# Accuracy and cost\n");
    let _ = writeln!(md, "Generated by\n\n```sh\n{command}\n```\n");
    let _ = writeln!(
        md,
        "({} mode: {} of {} planned runs, {:.0} s wall with {} child processes at a time; the runs' CPU times sum to {:.0} s, so a machine with that many otherwise idle cores needs about {:.0} s; `-- --quick` gives a reduced sweep in a few minutes, the full sweep is the command without it). Machine: see docs/performance.md. This file and `docs/img/accuracy_*.svg` are written entirely by the example; the raw results go to `target/accuracy_cost/runs-*.jsonl`, and `-- --from <that file>` rewrites the report from them.\n",
        if meta.quick { "quick" } else { "full" },
        rows.len(),
        meta.planned,
        meta.elapsed,
        meta.jobs,
        rows.iter()
            .map(|r| r.cpu)
            .filter(|c| c.is_finite())
            .sum::<f64>(),
        rows.iter()
            .map(|r| r.cpu)
            .filter(|c| c.is_finite())
            .sum::<f64>()
            / meta.jobs.max(1) as f64
    );
    let _ = writeln!(md, "## Method\n");
    let _ = writeln!(
        md,
        "* **Cases**: {}. *Error* is the largest relative error at the largest load level of the case against its external reference (`shellsph_validation`; the reference is only compared against).",
        CASES
            .iter()
            .map(|c| format!("`{}`", c.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        md,
        "* **Series**: one resolution series for the defaults and one for each alternative of each option dimension, the other options at their defaults (one at a time, not a full factorial). The refinement `r` scales the case's validated resolution, `dp = dp₁ / r`."
    );
    let _ = writeln!(md, "* **Defaults**: {}.", option_label(&base_options(1.0)));
    let _ = writeln!(md, "* **Dimensions and alternatives**:");
    for d in DIMENSIONS {
        let alts: Vec<String> = (0..d.alternatives.len())
            .map(|a| {
                let mut o = base_options(1.0);
                let applies: Vec<&str> = CASES
                    .iter()
                    .filter(|c| (d.alternatives[a])(&mut base_options(1.0), c.name))
                    .map(|c| c.name)
                    .collect();
                (d.alternatives[a])(&mut o, applies.first().copied().unwrap_or(""));
                if applies.len() == CASES.len() {
                    (d.show)(&o)
                } else {
                    format!("{} (only {})", (d.show)(&o), applies.join(", "))
                }
            })
            .collect();
        let _ = writeln!(
            md,
            "  * {}: default {}; alternatives {}",
            d.name,
            (d.show)(&base_options(1.0)),
            alts.join("; ")
        );
    }
    for c in CASES {
        let _ = writeln!(
            md,
            "* **Levels** of `{}`: r = {}{}",
            c.name,
            if meta.quick {
                format!(
                    "{} (alternatives: the first {QUICK_LEVELS})",
                    fmt_levels(c.levels)
                )
            } else {
                fmt_levels(c.levels)
            },
            if meta.quick || c.default_extra.is_empty() {
                String::new()
            } else {
                format!("; the defaults also at r = {}", fmt_levels(c.default_extra))
            }
        );
    }
    let _ = writeln!(
        md,
        "* **Step budget**: quasi-static tolerance 1e-5 (relative residual); each load level gets `{BUDGET:.0e} / (n₁ r²)` steps (about {BUDGET:.0e} particle-steps) for r ≤ 1 and `{BUDGET:.0e} r / n₁` beyond (finer levels need more steps), n₁ the particles at r = 1. A level that exhausts it is recorded as *step budget exhausted* and the finer levels of that series are *skipped*. A run whose solution turns non-finite is recorded as *diverged*."
    );
    let _ = writeln!(
        md,
        "* **Cost**: {}. Both are of the case's run (set-up included) in its own child process, which runs serially; *steps* are summed over the load levels; *particle-steps/s* = particles × steps / {}. *Peak RSS* is the child process's VmHWM from /proc/self/status, so it is per run (set-up, neighbour lists, state and the process itself). {} child processes run at a time (`--jobs N`).",
        if meta.wall_clock {
            "*wall time*, the elapsed time of the run (`--time wall`); CPU time is listed too"
        } else {
            "*run time* is the CPU time of the run's thread (/proc/self/schedstat): the wall time the serial run takes on a core of its own, and unlike the wall time not stretched by other processes sharing the machine (`--time wall` compares wall times instead); wall times are listed too"
        },
        if meta.wall_clock {
            "wall time"
        } else {
            "run time"
        },
        meta.jobs
    );
    let _ = writeln!(
        md,
        "* **Noise**: wall times carry the load of other processes on a shared machine (this report's runs saw wall/CPU ratios of {:.1} to {:.1}, median {:.1}). Particles, steps and errors are machine-independent; particles × steps is the cost measure no machine changes.\n",
        ratio(&rows, 0.0),
        ratio(&rows, 1.0),
        ratio(&rows, 0.5)
    );

    let mut recommendations = Vec::new();
    let mut never_pays: BTreeMap<String, Vec<&'static str>> = BTreeMap::new();
    for (ci, case) in CASES.iter().enumerate() {
        let runs: Vec<&Row> = rows.iter().filter(|r| r.run.case == ci).collect();
        if runs.is_empty() {
            continue;
        }
        let _ = writeln!(md, "## {}\n", case.name);
        // series in table order: defaults first, then DIMENSIONS order
        let mut series: Vec<Series> = runs.iter().map(|r| r.run.series).collect();
        series.sort();
        series.dedup();
        let ok: Vec<&Row> = runs.iter().copied().filter(|r| r.ok()).collect();
        let front: Vec<bool> = ok
            .iter()
            .map(|p| {
                !ok.iter().any(|q| {
                    q.time <= p.time && q.error <= p.error && (q.time < p.time || q.error < p.error)
                })
            })
            .collect();
        let _ = writeln!(md, "### Convergence\n");
        let _ = writeln!(
            md,
            "Observed order `p` in `error ∝ dp^p`: least-squares slope of log error against log dp over the levels that finished (listed). *Monotone*: the error falls at every refinement; where it does not, `p` is a poor summary. *Sign change*: the signed error of the worst quantity changes sign within the series (the measured value crosses the reference), so a small error at one level may be a crossing rather than convergence. An error that stops falling usually means the reference's own accuracy (or the solver tolerance) has been reached. The ratios to the defaults are geometric means over the levels both series finished (error ratio < 1: more accurate; cost ratios > 1: dearer).\n"
        );
        let _ = writeln!(
            md,
            "| series | levels used (r) | p | monotone | errors | error / defaults | particle-steps / defaults | {} / defaults | runs on the Pareto front |",
            meta.time_name()
        );
        let _ = writeln!(md, "|---|---|---:|---|---|---:|---:|---:|---:|");
        // geometric mean over the levels both this series and the defaults finished
        let vs_defaults = |s: &Series, f: &dyn Fn(&Row) -> f64| -> String {
            let logs: Vec<f64> = ok
                .iter()
                .filter(|r| r.run.series == *s)
                .filter_map(|r| {
                    ok.iter()
                        .find(|d| d.run.series.is_none() && d.run.level == r.run.level)
                        .map(|d| (f(r) / f(d)).ln())
                })
                .filter(|l| l.is_finite())
                .collect();
            if s.is_none() || logs.is_empty() {
                "–".into()
            } else {
                format!(
                    "{:.2}",
                    (logs.iter().sum::<f64>() / logs.len() as f64).exp()
                )
            }
        };
        for s in &series {
            let mut pts: Vec<(f64, f64)> = ok
                .iter()
                .filter(|r| r.run.series == *s)
                .map(|r| (r.run.refinement, r.error))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let on_front = ok
                .iter()
                .zip(&front)
                .filter(|(r, f)| r.run.series == *s && **f)
                .count();
            let failed: Vec<String> = runs
                .iter()
                .filter(|r| r.run.series == *s && !r.ok())
                .map(|r| format!("{} at r = {}", r.status, r.run.refinement))
                .collect();
            let monotone = pts.windows(2).all(|w| w[1].1 < w[0].1);
            let mut signs: Vec<(f64, f64)> = ok
                .iter()
                .filter(|r| r.run.series == *s && r.signed.is_finite())
                .map(|r| (r.run.refinement, r.signed.signum()))
                .collect();
            signs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let signs: Vec<f64> = signs.into_iter().map(|x| x.1).collect();
            let sign_change = signs.windows(2).any(|w| w[0] != w[1]);
            let p = order(&pts);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {}{} | {} | {} | {} | {} |",
                series_name(*s, ci),
                fmt_levels(&pts.iter().map(|p| p.0).collect::<Vec<_>>()),
                p.map(|p| format!("{p:.2}")).unwrap_or("–".into()),
                match (pts.len() < 2, monotone, sign_change) {
                    (true, _, _) => "–",
                    (false, true, false) => "yes",
                    (false, true, true) => "yes (**sign change**)",
                    (false, false, false) => "**no**",
                    (false, false, true) => "**no** (**sign change**)",
                },
                pts.iter()
                    .map(|p| format!("{:.3} %", 100.0 * p.1))
                    .collect::<Vec<_>>()
                    .join(" → "),
                if failed.is_empty() {
                    String::new()
                } else {
                    format!(
                        "{}{}",
                        if pts.is_empty() { "" } else { "; " },
                        failed.join(", ")
                    )
                },
                vs_defaults(s, &|r| r.error),
                vs_defaults(s, &|r| r.particles as f64 * r.steps as f64),
                vs_defaults(s, &|r| r.time),
                on_front
            );
            if s.is_some() && on_front == 0 {
                never_pays
                    .entry(series_name(*s, ci))
                    .or_default()
                    .push(case.name);
            }
        }
        let file = format!("img/accuracy_{}.svg", case.name);
        if !ok.is_empty() {
            match plot(
                &format!("{}/{file}", out_dir()),
                &format!("{}: error against {}", case.name, meta.time_name()),
                &format!("{} [s]", meta.time_name()),
                &ok,
                &front,
            ) {
                Ok(()) => {
                    let _ = writeln!(
                        md,
                        "\n![{}: error against {}, Pareto front in red]({file})\n",
                        case.name,
                        meta.time_name()
                    );
                }
                Err(e) => {
                    let _ = writeln!(md, "\n(plot failed: {e})\n");
                }
            }
        }
        let _ = writeln!(md, "### Pareto-optimal runs (fastest first)\n");
        let _ = writeln!(
            md,
            "No other run of this case is both faster and more accurate.\n"
        );
        let _ = writeln!(
            md,
            "| {} [s] | error | particles | steps | series | r |",
            meta.time_name()
        );
        let _ = writeln!(md, "|---:|---:|---:|---:|---|---:|");
        let mut fr: Vec<&&Row> = ok
            .iter()
            .zip(&front)
            .filter(|(_, f)| **f)
            .map(|(r, _)| r)
            .collect();
        fr.sort_by(|a, b| a.time.total_cmp(&b.time));
        for r in &fr {
            let _ = writeln!(
                md,
                "| {:.2} | {:.3} % | {} | {} | {} | {} |",
                r.time,
                100.0 * r.error,
                r.particles,
                r.steps,
                series_name(r.run.series, r.run.case),
                r.run.refinement
            );
        }
        let _ = writeln!(md, "\n### All runs\n");
        let _ = writeln!(
            md,
            "| series | r | particles | steps | run (CPU) [s] | wall [s] | particle-steps/s | peak RSS [MB] | error | status |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|");
        let mut sorted: Vec<&Row> = runs.clone();
        sorted.sort_by(|a, b| {
            a.run
                .series
                .cmp(&b.run.series)
                .then(a.run.refinement.total_cmp(&b.run.refinement))
        });
        for r in sorted {
            let ok = r.ok();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} | {:.2} | {} | {:.1} | {} | {} |",
                series_name(r.run.series, r.run.case),
                r.run.refinement,
                if ok {
                    r.particles.to_string()
                } else {
                    "–".into()
                },
                if ok {
                    r.steps.to_string()
                } else {
                    "–".into()
                },
                r.cpu,
                r.wall,
                if ok {
                    format!("{:.3e}", r.particles as f64 * r.steps as f64 / r.time)
                } else {
                    "–".into()
                },
                r.peak_mb,
                if ok {
                    format!("{:.3} %", 100.0 * r.error)
                } else {
                    "–".into()
                },
                if r.detail.is_empty() {
                    r.status.clone()
                } else {
                    format!("{}: {}", r.status, r.detail.replace('|', "/"))
                }
            );
        }
        let _ = writeln!(md);
        for target in [0.01, 0.001] {
            let reaching = |defaults_only: bool| {
                ok.iter().copied().filter(move |r| {
                    r.error <= target && (!defaults_only || r.run.series.is_none())
                })
            };
            let line = |which: &str, r: &Row| {
                format!(
                    "| {} | {} % | {which} | {} | {:.2} s | {:.3e} | {:.3} % | r = {} · {} |",
                    case.name,
                    100.0 * target,
                    r.particles,
                    r.time,
                    r.particles as f64 * r.steps as f64,
                    100.0 * r.error,
                    r.run.refinement,
                    option_label(&r.options())
                )
            };
            let fastest = reaching(false).min_by(|a, b| a.time.total_cmp(&b.time));
            let fewest = reaching(false).min_by_key(|r| r.particles * r.steps);
            let defaults = reaching(true).min_by(|a, b| a.time.total_cmp(&b.time));
            match fastest {
                Some(b) => recommendations.push(line("fastest run", b)),
                None => recommendations.push(format!(
                    "| {} | {} % | – | – | – | – | – | not reached: the best run of this case has {:.3} % |",
                    case.name,
                    100.0 * target,
                    100.0 * ok.iter().map(|r| r.error).fold(f64::INFINITY, f64::min)
                )),
            }
            if let (Some(f), Some(b)) = (fewest, fastest)
                && !std::ptr::eq(f, b)
            {
                recommendations.push(line("fewest particle-steps", f));
            }
            match (defaults, fastest) {
                (Some(d), Some(b)) if !std::ptr::eq(d, b) => {
                    recommendations.push(line("defaults only", d));
                }
                (None, Some(_)) => recommendations.push(format!(
                    "| {} | {} % | defaults only | – | – | – | – | not reached with the default options |",
                    case.name,
                    100.0 * target
                )),
                _ => {}
            }
        }
    }
    let _ = writeln!(md, "## Recommendations\n");
    let _ = writeln!(
        md,
        "For each case and target error: the measured run with the least {} that reaches it, with all its options; the one with the fewest particle-steps (the cost no machine changes) where that is another run; and the fastest run with the default options where that is another run. Only measured runs are listed: a target finer than every run of a case says *not reached*.\n",
        meta.time_name()
    );
    let _ = writeln!(
        md,
        "| case | target | choice | particles | {} | particle-steps | error | options |",
        meta.time_name()
    );
    let _ = writeln!(md, "|---|---:|---|---:|---:|---:|---:|---|");
    for r in recommendations {
        let _ = writeln!(md, "{r}");
    }
    let _ = writeln!(
        md,
        "\n## Alternatives without a Pareto-optimal run (per case)\n"
    );
    if never_pays.is_empty() {
        let _ = writeln!(md, "Every alternative has at least one Pareto-optimal run.");
    }
    for (s, cs) in &never_pays {
        let _ = writeln!(md, "* {s}: {}", cs.join(", "));
    }
    // sections other examples own (between their `<!-- name:begin` / `<!-- name:end -->`
    // markers, e.g. shell_vs_solid's) are carried over from the file being replaced
    let path = format!("{}/accuracy.md", out_dir());
    let old = std::fs::read_to_string(&path).unwrap_or_default();
    for (begin, end) in [("<!-- shell-vs-solid:begin", "<!-- shell-vs-solid:end -->")] {
        if let (Some(a), Some(b)) = (old.find(begin), old.find(end))
            && b > a
        {
            let _ = writeln!(md, "\n{}", &old[a..b + end.len()]);
        }
    }
    std::fs::write(&path, md).expect("write accuracy.md");
}
