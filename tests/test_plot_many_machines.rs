//! Figures of runs with many machines stay legible: beyond `MAX_DRAWN` machines a run draws
//! the ones of largest angle excursion over a min–max envelope of all, and the legend says
//! so; a two-machine figure keeps one line per machine and no envelope.

use std::path::PathBuf;

use pgdsl_suite::plot::{ControlSignal, Figure, FigureRun, MAX_DRAWN, write_figure};
use systems::plant::{CoiTrace, MachineSample, Trace};

/// `n` machines swinging with amplitude `(i + 1)` degrees around a drifting common angle
/// (machine `i` swings `i + 1` degrees), with a centre of inertia when `coi`.
fn trace(n: usize, coi: bool) -> Trace {
    let mut tr = Trace::new(n);
    if coi {
        tr.coi = Some(CoiTrace::default());
    }
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        let drift = 30.0 * t;
        let samples: Vec<MachineSample> = (0..n)
            .map(|i| MachineSample {
                delta: (drift + (i + 1) as f64 * (5.0 * t).sin()).to_radians(),
                omega: 0.1 * i as f64 * (5.0 * t).cos(),
                v_t: 1.0,
                e_f: 2.0,
                ..MachineSample::default()
            })
            .collect();
        tr.push(t, &samples);
        if let Some(c) = tr.coi.as_mut() {
            c.delta_deg.push(drift);
            c.omega.push(0.0);
        }
    }
    tr
}

fn draw(name: &str, trace: &Trace, machines: &[String]) -> String {
    let stem = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let figure = Figure {
        title: name.into(),
        horizon: 2.0,
        control: ControlSignal::FieldVoltage,
        runs: vec![FigureRun {
            label: "open loop",
            trace,
            dashed: false,
        }],
        machines,
    };
    let [png, svg] = write_figure(&figure, &stem).unwrap();
    assert!(std::fs::metadata(png).unwrap().len() > 0);
    std::fs::read_to_string(svg).unwrap()
}

/// The SVG holds each legend text on a line of its own.
fn has_label(svg: &str, machine: usize) -> bool {
    let label = format!("gen {machine} — open loop");
    svg.lines().any(|l| l.trim() == label)
}

#[test]
fn many_machines_draw_the_largest_excursions_over_an_envelope() {
    let tr = trace(12, true);
    let names: Vec<String> = (1..=12).map(|i| format!("{i}_1")).collect();
    let svg = draw("many_machines", &tr, &names);
    assert!(
        svg.contains("all 12 machines (min–max)"),
        "legend names the envelope"
    );
    assert!(svg.contains(&format!("the {MAX_DRAWN} of largest angle excursion (rel. COI)")));
    assert!(svg.contains("relative to the centre of inertia"));
    // The eight largest swings are machines 5..=12; machines 1..=4 are only in the envelope.
    // Each drawn line is named at its end by the machine's name; the legend holds the envelope.
    let named = |i: usize| svg.lines().any(|l| l.trim() == format!("{i}_1"));
    for i in 5..=12 {
        assert!(named(i), "machine {i}_1 drawn and named");
    }
    for i in 1..=4 {
        assert!(!named(i), "machine {i}_1 not drawn");
    }
    assert!(!svg.contains("— open loop<") && !(1..=12).any(|i| has_label(&svg, i)));
}

#[test]
fn two_machines_draw_every_machine_without_envelope() {
    let svg = draw("two_machines", &trace(2, false), &[]);
    assert!(has_label(&svg, 1) && has_label(&svg, 2));
    assert!(!svg.contains("min–max"));
    assert!(!svg.contains("centre of inertia"));
}
