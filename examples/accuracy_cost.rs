//! The accuracy/cost report: what each numerical option buys in accuracy and costs in time.
//!
//! Sweeps the benchmark cases of `shellsph::cases` (Sze 3.1 at Pmax, the SSSS plate and,
//! when present, the Scordelis–Lo roof) over resolution, kernel, h/dp, Gauss points, force
//! form, rotary-inertia balancing, time-step safety factor, hourglass coefficient and the
//! quasi-static relaxation scheme. Every configuration runs in a child process of this
//! binary (`accuracy_cost --single <json>`), so that the peak memory (VmHWM) is per run.
//! Writes `docs/accuracy.md` and `docs/img/*.svg` (hand-written SVG: no fonts needed).
//!
//! Regenerate: `cargo run --release --features plot --example accuracy_cost` (full sweep,
//! two runs at a time) or add `-- --quick` for a reduced sweep.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

use serde_json::{Value, json};
use shellsph::cases::{self, CaseOptions};
use shellsph::prelude::*;
use shellsph::quasistatic::Relaxation;

/// One run's configuration (also its JSON on the child's command line).
#[derive(Clone, Debug)]
struct Config {
    group: String,
    case: String,
    refinement: f64,
    kernel: String,
    h_over_dp: f64,
    gauss: usize,
    form: String,
    balance: bool,
    safety: f64,
    hourglass: f64,
    relaxation: String,
}

impl Config {
    fn base(case: &str, group: &str) -> Self {
        Self {
            group: group.into(),
            case: case.into(),
            refinement: 1.0,
            kernel: "wendland".into(),
            h_over_dp: 1.3,
            gauss: 2,
            form: "symmetric".into(),
            balance: true,
            safety: 0.5,
            hourglass: 0.03,
            relaxation: "fire".into(),
        }
    }
    fn to_json(&self) -> Value {
        json!({"group": self.group, "case": self.case, "refinement": self.refinement, "kernel": self.kernel,
               "h_over_dp": self.h_over_dp, "gauss": self.gauss, "form": self.form, "balance": self.balance,
               "safety": self.safety, "hourglass": self.hourglass, "relaxation": self.relaxation})
    }
    fn from_json(v: &Value) -> Option<Self> {
        Some(Self {
            group: v["group"].as_str()?.into(),
            case: v["case"].as_str()?.into(),
            refinement: v["refinement"].as_f64()?,
            kernel: v["kernel"].as_str()?.into(),
            h_over_dp: v["h_over_dp"].as_f64()?,
            gauss: v["gauss"].as_u64()? as usize,
            form: v["form"].as_str()?.into(),
            balance: v["balance"].as_bool()?,
            safety: v["safety"].as_f64()?,
            hourglass: v["hourglass"].as_f64()?,
            relaxation: v["relaxation"].as_str()?.into(),
        })
    }
    fn label(&self) -> String {
        format!(
            "ref {} · {} · h/dp {} · {} GP · {} · bal {} · s {} · c_hg {} · {}",
            self.refinement,
            self.kernel,
            self.h_over_dp,
            self.gauss,
            self.form,
            if self.balance { "on" } else { "off" },
            self.safety,
            self.hourglass,
            self.relaxation
        )
    }
}

/// Lowest bending frequency [rad/s] of each case's model (beam or Navier plate formula),
/// used only to set the plain viscous scheme's damping `c = 2 ω₁`.
fn omega1(case: &str) -> f64 {
    match case {
        // strip: L = 10, EI = 100 per unit width, ρ t = 0.1
        "sze_3_1_end_shear" => 1.875_f64.powi(2) * (100.0_f64 / (0.1 * 1.0e4)).sqrt(),
        // strip: L = 12, EI = 100 per unit width, ρ t = 0.1
        "sze_3_2_roll_up" => 1.875_f64.powi(2) * (100.0_f64 / (0.1 * 12.0_f64.powi(4))).sqrt(),
        // plate a = 1, E = 1e6, ν = 0.3, t = 0.02, ρ = 1
        "plate_ssss_uniform" => {
            let d = 1.0e6 * 0.02_f64.powi(3) / (12.0 * (1.0 - 0.09));
            2.0 * std::f64::consts::PI.powi(2) * (d / 0.02).sqrt()
        }
        _ => 0.0,
    }
}

fn options(c: &Config) -> Result<CaseOptions> {
    let mut o = CaseOptions::new().refined(c.refinement);
    o.params.kernel = if c.kernel == "cubic" {
        KernelKind::CubicSpline
    } else {
        KernelKind::WendlandC2
    };
    o.params.h_over_dp = c.h_over_dp;
    o.params.gauss_points = c.gauss;
    o.params.force_form = if c.form == "collocation" {
        ForceForm::Collocation
    } else {
        ForceForm::Symmetric
    };
    o.params.time_step_safety = c.safety;
    o.params.parallelism = Parallelism::Serial;
    o.hourglass = c.hourglass;
    o.quasi_static.balance_rotary_inertia = c.balance;
    o.quasi_static.tolerance = 1e-5;
    o.quasi_static.max_steps_per_level = 3_000_000;
    match c.relaxation.as_str() {
        "viscous" => {
            o.quasi_static.relaxation = Relaxation::Viscous {
                coefficient: 2.0 * omega1(&c.case),
            };
        }
        "fire_measured" => o.quasi_static.measured_critical_step = true,
        _ => {}
    }
    Ok(o)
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

/// Child: run one configuration, print one JSON line.
fn single(arg: &str) -> Value {
    let v: Value = serde_json::from_str(arg).unwrap_or(Value::Null);
    let Some(c) = Config::from_json(&v) else {
        return json!({"status": "bad config"});
    };
    let Some(case) = cases::all().into_iter().find(|k| k.name == c.case) else {
        return json!({"config": v, "status": "no such case"});
    };
    let start = Instant::now();
    let run = options(&c).and_then(|o| (case.run)(&o));
    let wall = start.elapsed().as_secs_f64();
    match run {
        Ok(ms) => {
            // error at the largest load level; steps summed over distinct levels
            let last_level = ms
                .iter()
                .filter_map(|m| m.quantity.split('@').nth(1))
                .next_back()
                .map(str::to_string);
            let at_last: Vec<_> = ms
                .iter()
                .filter(|m| {
                    last_level
                        .as_deref()
                        .is_none_or(|l| m.quantity.ends_with(l))
                })
                .collect();
            let err = at_last
                .iter()
                .map(|m| m.rel_error().abs())
                .fold(0.0, f64::max);
            let mut levels = BTreeMap::new();
            for m in &ms {
                levels.insert(
                    m.quantity.split('@').nth(1).unwrap_or("").to_string(),
                    m.steps,
                );
            }
            let steps: u64 = levels.values().sum();
            let particles = ms.first().map(|m| m.particles).unwrap_or(0);
            json!({"config": v, "status": "ok", "error": err, "wall_s": wall, "steps": steps, "particles": particles,
                   "rate": particles as f64 * steps as f64 / wall, "peak_kb": peak_kb()})
        }
        Err(e) => {
            json!({"config": v, "status": format!("{e}"), "wall_s": wall, "peak_kb": peak_kb()})
        }
    }
}

fn sweep(quick: bool, names: &[&str]) -> Vec<Config> {
    let mut out = Vec::new();
    let mut cases_run = vec!["sze_3_1_end_shear", "plate_ssss_uniform"];
    if names.contains(&"scordelis_lo") {
        cases_run.push("scordelis_lo");
    }
    for case in cases_run {
        let strip = case == "sze_3_1_end_shear";
        let refs: Vec<f64> = match (case, quick) {
            ("sze_3_1_end_shear", true) => vec![0.5, 0.75, 1.0],
            ("sze_3_1_end_shear", false) => vec![0.5, 0.75, 1.0, 1.5],
            (_, true) => vec![0.5, 0.75],
            (_, false) => vec![0.5, 0.75, 1.0, 1.25],
        };
        let base_ref = if strip { 1.0 } else { 0.75 };
        for &r in &refs {
            let mut c = Config::base(case, "resolution");
            c.refinement = r;
            out.push(c.clone());
            if !quick {
                c.group = "resolution (cubic spline)".into();
                c.kernel = "cubic".into();
                out.push(c);
            }
        }
        let b = || {
            let mut c = Config::base(case, "");
            c.refinement = base_ref;
            c
        };
        let mut push = |group: &str, f: &dyn Fn(&mut Config)| {
            let mut c = b();
            c.group = group.into();
            f(&mut c);
            out.push(c);
        };
        for h in [1.1, 1.5, 2.0] {
            push("h/dp", &|c| c.h_over_dp = h);
        }
        for g in [3, 5] {
            push("Gauss points", &|c| c.gauss = g);
        }
        push("force form", &|c| c.form = "collocation".into());
        push("kernel", &|c| c.kernel = "cubic".into());
        push("rotary-inertia balance", &|c| c.balance = false);
        for s in [0.3, 0.8] {
            push("time-step safety", &|c| c.safety = s);
        }
        for hg in [0.0, 0.01, 0.1] {
            push("hourglass c_hg", &|c| c.hourglass = hg);
        }
        if !quick || strip {
            push("relaxation", &|c| c.relaxation = "viscous".into());
            push("relaxation", &|c| c.relaxation = "fire_measured".into());
        }
    }
    out
}

/// Least-squares slope of log(error) against log(dp) (dp ∝ 1/refinement).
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
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Error against wall time on log–log axes, Pareto front joined, as a stand-alone SVG.
fn svg(title: &str, pts: &[(f64, f64, bool)]) -> String {
    let (w, h, m) = (640.0, 420.0, 60.0);
    let lx: Vec<f64> = pts.iter().map(|p| p.0.log10()).collect();
    let ly: Vec<f64> = pts.iter().map(|p| p.1.max(1e-6).log10()).collect();
    let (x0, x1) = (
        lx.iter().cloned().fold(f64::INFINITY, f64::min).floor(),
        lx.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (y0, y1) = (
        ly.iter().cloned().fold(f64::INFINITY, f64::min).floor(),
        ly.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (x1, y1) = (x1.max(x0 + 1.0), y1.max(y0 + 1.0));
    let sx = |v: f64| m + (v - x0) / (x1 - x0) * (w - 1.5 * m);
    let sy = |v: f64| h - m - (v - y0) / (y1 - y0) * (h - 1.8 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="{}" y="20" text-anchor="middle" font-size="14">{title}</text>"#,
        w / 2.0
    );
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        0.8 * m,
        w - 1.5 * m,
        h - 1.8 * m
    );
    let mut k = x0;
    while k <= x1 + 1e-9 {
        let _ = writeln!(
            s,
            r#"<line x1="{0}" x2="{0}" y1="{1}" y2="{2}" stroke="lightgrey"/><text x="{0}" y="{3}" text-anchor="middle">1e{k}</text>"#,
            sx(k),
            0.8 * m,
            h - m,
            h - m + 16.0
        );
        k += 1.0;
    }
    let mut k = y0;
    while k <= y1 + 1e-9 {
        let _ = writeln!(
            s,
            r#"<line x1="{m}" x2="{0}" y1="{1}" y2="{1}" stroke="lightgrey"/><text x="{2}" y="{3}" text-anchor="end">1e{k}</text>"#,
            w - 0.5 * m,
            sy(k),
            m - 4.0,
            sy(k) + 4.0
        );
        k += 1.0;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">wall time [s]</text>"#,
        w / 2.0,
        h - 12.0
    );
    let _ = writeln!(
        s,
        r#"<text x="14" y="{}" text-anchor="middle" transform="rotate(-90 14 {})">relative error [-]</text>"#,
        h / 2.0,
        h / 2.0
    );
    let mut front: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.2)
        .map(|p| (sx(p.0.log10()), sy(p.1.max(1e-6).log10())))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    if front.len() > 1 {
        let path: Vec<String> = front
            .iter()
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="crimson" stroke-width="1.5"/>"#,
            path.join(" ")
        );
    }
    for (i, p) in pts.iter().enumerate() {
        let colour = if p.2 { "crimson" } else { "steelblue" };
        let _ = writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{colour}"><title>run {i}</title></circle>"#,
            sx(lx[i]),
            sy(ly[i])
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" fill="crimson">— Pareto front</text>"#,
        w - 1.4 * m - 60.0,
        0.8 * m + 16.0
    );
    s.push_str("</svg>\n");
    s
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--single") {
        println!(
            "{}",
            single(args.get(k + 1).map(String::as_str).unwrap_or(""))
        );
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let names: Vec<&str> = cases::all().iter().map(|c| c.name).collect();
    let configs = sweep(quick, &names);
    let exe = std::env::current_exe().expect("own executable");
    let started = Instant::now();
    let jobs = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(2);
    let mut results: Vec<Value> = Vec::new();
    for chunk in configs.chunks(jobs) {
        let children: Vec<_> = chunk
            .iter()
            .map(|c| {
                Command::new(&exe)
                    .arg("--single")
                    .arg(c.to_json().to_string())
                    .output()
            })
            .collect();
        for (c, out) in chunk.iter().zip(children) {
            let v = out
                .ok()
                .and_then(|o| {
                    String::from_utf8_lossy(&o.stdout)
                        .lines()
                        .last()
                        .and_then(|l| serde_json::from_str::<Value>(l).ok())
                })
                .unwrap_or_else(|| json!({"config": c.to_json(), "status": "child failed"}));
            eprintln!(
                "[{:7.1} s] {} {}: {}",
                started.elapsed().as_secs_f64(),
                c.case,
                c.label(),
                v
            );
            results.push(v);
            report(
                &results,
                quick,
                jobs,
                started.elapsed().as_secs_f64(),
                configs.len(),
            );
        }
    }
    eprintln!(
        "wrote docs/accuracy.md in {:.0} s",
        started.elapsed().as_secs_f64()
    );
}

/// Write docs/accuracy.md and the SVGs from the results so far.
fn report(results: &[Value], quick: bool, jobs: usize, elapsed: f64, planned: usize) {
    std::fs::create_dir_all("docs/img").expect("docs/img");
    let mut md = String::new();
    let _ = writeln!(md, "# Accuracy and cost\n");
    let _ = writeln!(
        md,
        "Generated by `cargo run --release --features plot --example accuracy_cost{}` ({} of {} planned runs, {:.0} s wall on {} parallel child processes; machine: see docs/performance.md). Each run is a child process, so the peak memory is per run. Error: the largest relative error at the largest load level of the case against its reference (`shellsph::cases`). Quasi-static runs use FIRE, tolerance 1e-5, unless the *relaxation* column says otherwise (`viscous`: plain viscous DR with `c = 2 ω₁`; `fire_measured`: FIRE bounded by the power-iteration critical step).\n",
        if quick { " -- --quick" } else { "" },
        results.len(),
        planned,
        elapsed,
        jobs
    );
    let _ = writeln!(
        md,
        "Wall times are those of the machine at the time of the run; on a shared machine they carry the load of other processes (the same configuration has been seen to take 19 s to 66 s). Steps, particles and errors are machine-independent; compare cost by steps × particles when the wall times are noisy.\n"
    );
    let mut by_case: BTreeMap<String, Vec<(Config, Value)>> = BTreeMap::new();
    for r in results {
        if let Some(c) = Config::from_json(&r["config"]) {
            by_case
                .entry(c.case.clone())
                .or_default()
                .push((c, r.clone()));
        }
    }
    let mut recommendations = Vec::new();
    for (case, runs) in &by_case {
        let _ = writeln!(md, "## {case}\n");
        let _ = writeln!(
            md,
            "| group | options | particles | steps | wall [s] | particle-steps/s | peak RSS [MB] | error | status |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---|");
        let mut pts = Vec::new();
        for (c, r) in runs {
            let ok = r["status"] == "ok";
            let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} | {:.3e} | {:.1} | {} | {} |",
                c.group,
                c.label(),
                r["particles"]
                    .as_u64()
                    .map(|p| p.to_string())
                    .unwrap_or("–".into()),
                r["steps"]
                    .as_u64()
                    .map(|p| p.to_string())
                    .unwrap_or("–".into()),
                f("wall_s"),
                f("rate"),
                f("peak_kb") / 1024.0,
                if ok {
                    format!("{:.3} %", 100.0 * f("error"))
                } else {
                    "–".into()
                },
                r["status"].as_str().unwrap_or("?")
            );
            if ok && f("error").is_finite() {
                pts.push((f("wall_s"), f("error"), c.clone(), f("particles")));
            }
        }
        // Pareto front: no other run both faster and more accurate
        let flags: Vec<bool> = pts
            .iter()
            .map(|p| {
                !pts.iter()
                    .any(|q| q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
            })
            .collect();
        let _ = writeln!(
            md,
            "\nObserved convergence order `p` in `error ∝ dp^p` (least squares over the resolution levels):\n"
        );
        for group in ["resolution", "resolution (cubic spline)"] {
            let rp: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.2.group == group)
                .map(|p| (p.2.refinement, p.1))
                .collect();
            match order(&rp) {
                Some(o) => {
                    let _ = writeln!(md, "* {group}: p = {o:.2} over {} levels", rp.len());
                }
                None => {
                    let _ = writeln!(md, "* {group}: not enough converged levels");
                }
            }
        }
        let file = format!("img/accuracy_{case}.svg");
        let svg_pts: Vec<(f64, f64, bool)> = pts
            .iter()
            .zip(&flags)
            .map(|(p, &f)| (p.0, p.1, f))
            .collect();
        if !svg_pts.is_empty() {
            std::fs::write(
                format!("docs/{file}"),
                svg(&format!("{case}: error vs wall time"), &svg_pts),
            )
            .expect("write svg");
            let _ = writeln!(
                md,
                "\n![{case}: error against wall time, Pareto front in red]({file})\n"
            );
        }
        let _ = writeln!(md, "Pareto-optimal runs (fastest first):\n");
        let mut front: Vec<_> = pts
            .iter()
            .zip(&flags)
            .filter(|(_, f)| **f)
            .map(|(p, _)| p)
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        for p in &front {
            let _ = writeln!(
                md,
                "* {:.2} s, error {:.3} %: {} ({} particles)",
                p.0,
                100.0 * p.1,
                p.2.label(),
                p.3
            );
        }
        if let Some(best) = front.iter().find(|p| p.1 <= 0.01) {
            recommendations.push(format!(
                "| {case} | 1 % | {} | {:.2} s | {:.3} % | {} |",
                best.3,
                best.0,
                100.0 * best.1,
                best.2.label()
            ));
        } else {
            recommendations.push(format!("| {case} | 1 % | – | – | – | no run reached 1 % |"));
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "## Recommendations\n");
    let _ = writeln!(
        md,
        "The cheapest measured run that reaches the target (from the Pareto fronts above):\n"
    );
    let _ = writeln!(md, "| case | target | particles | wall | error | options |");
    let _ = writeln!(md, "|---|---|---:|---:|---:|---|");
    for r in recommendations {
        let _ = writeln!(md, "{r}");
    }
    std::fs::write("docs/accuracy.md", md).expect("write docs/accuracy.md");
}
