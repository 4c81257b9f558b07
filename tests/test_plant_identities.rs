//! The model right-hand side against independent computations: phasor network solution,
//! finite-difference identities of (8)–(11), energy conservation of the lossless classical
//! model, and the inverse transform (62) with the interconnection γ_i of (16).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use systems::cases::{LineReading, paper_case};
use systems::plant::nalgebra::{Complex, DVector};
use systems::plant::network::admittance_matrix;
use systems::plant::{
    Evaluation, ExcitationAdapter, FieldController, FieldLimits, LineData, LocalMeasurement, MachineControl,
    MachineData, MachineState, NetworkBuilder, OperatingPoint, Plant, ReducedNetwork, STATES_PER_MACHINE,
    Topology, closed_loop_derivative, linear_excitation_law,
};

fn random_state(rng: &mut ChaCha8Rng, op: &OperatingPoint, n: usize) -> Vec<f64> {
    let mut x = op.state.clone();
    for i in 0..n {
        let k = i * STATES_PER_MACHINE;
        x[k] += rng.random_range(-0.8..0.8);
        x[k + 1] = rng.random_range(-3.0..3.0);
        x[k + 2] += rng.random_range(-0.15..0.15);
    }
    x
}

/// The paper's plant with lossy lines and line charging added, so the G terms are exercised.
fn lossy_plant() -> (Plant, Vec<f64>) {
    let case = paper_case(1).unwrap();
    let net = case.network.clone();
    let mut nb = NetworkBuilder::new();
    for bus in net.buses() {
        match bus.kind {
            systems::plant::BusKind::Transfer => nb.add_bus(&bus.name).unwrap(),
            systems::plant::BusKind::Infinite { v, angle } => {
                nb.add_infinite_bus(&bus.name, v, angle).unwrap()
            }
        };
    }
    for l in net.lines() {
        let lossy = LineData {
            r: 0.1 * l.x,
            b_charging: 0.05,
            ..l.clone()
        };
        nb.add_line(lossy).unwrap();
    }
    let plant = Plant::new(nb.build().unwrap(), case.machines.clone(), case.omega0).unwrap();
    let x = plant.initialize(&case.setpoints).unwrap().state;
    (plant, x)
}

/// Phasors: with `E_k = E'_k e^{jδ_k}`, `I = Y_red E`, `S_i = E_i conj(I_i) = P_e + jQ_e`,
/// `I_i e^{−jδ_i} = I_q − j I_d`, and `V_t = |E' − j x'_d (I_q − j I_d)|`. The HV bus voltage
/// of the full (unreduced) network must also equal `E' − j(x'_d + x_T) I`.
#[test]
fn network_quantities_match_a_phasor_solution() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (lossy, x_lossy) = lossy_plant();
    let case = paper_case(1).unwrap();
    let study = case.study(LineReading::Double).unwrap();
    let lossless_op = study.plant.initialize(&study.setpoints).unwrap();
    for (plant, base) in [(&study.plant, lossless_op.state.clone()), (&lossy, x_lossy)] {
        let op = OperatingPoint {
            machines: Vec::new(),
            state: base,
            newton_iterations: 0,
            residual: 0.0,
        };
        let net = plant.reduce_intact().unwrap();
        for _ in 0..20 {
            let x = random_state(&mut rng, &op, 2);
            let el = plant.electrical(&net, &x);
            let e = node_phasors(&net, &x);
            let y = net.g.map(|g| Complex::new(g, 0.0)) + net.b.map(|b| Complex::new(0.0, b));
            let i_net = &y * &e;
            for (i, m) in plant.machines().iter().enumerate() {
                let s = e[i] * i_net[i].conj();
                assert!((s.re - el[i].p_e).abs() < 1e-12 && (s.im - el[i].q_e).abs() < 1e-12);
                let rot = i_net[i] * Complex::from_polar(1.0, -x[i * STATES_PER_MACHINE]);
                assert!((rot.re - el[i].i_q).abs() < 1e-12 && (-rot.im - el[i].i_d).abs() < 1e-12);
                let e_prime = MachineState::read(&x, i).e_q_prime;
                let v_t = Complex::new(e_prime, 0.0) - Complex::new(0.0, m.x_d_prime) * rot;
                assert!((v_t.norm() - el[i].v_t).abs() < 1e-12);
                // Identities of Remark 4 (with the sign of (9)–(10)).
                assert!((el[i].p_e - e_prime * el[i].i_q).abs() < 1e-12);
                assert!((el[i].q_e - e_prime * el[i].i_d).abs() < 1e-12);
            }
            check_full_network(plant, &x, &e, &i_net);
        }
    }
}

fn node_phasors(net: &ReducedNetwork, x: &[f64]) -> DVector<Complex<f64>> {
    let n = net.n_machines;
    DVector::from_fn(net.n_nodes(), |k, _| {
        if k < n {
            let s = MachineState::read(x, k);
            Complex::from_polar(s.e_q_prime, s.delta)
        } else {
            let (v, a) = net.sources[k - n];
            Complex::from_polar(v, a)
        }
    })
}

/// Solves the unreduced network for the bus voltages and compares the machine terminal
/// (HV) buses with `E − j(x'_d + x_T) I`.
fn check_full_network(plant: &Plant, x: &[f64], e: &DVector<Complex<f64>>, i_net: &DVector<Complex<f64>>) {
    let full = admittance_matrix(plant.network(), plant.attachments(), &Topology::intact(), &[]).unwrap();
    let k = full.n_kept;
    let m = full.y.nrows() - k;
    let y_ee = full.y.view((k, k), (m, m)).clone_owned();
    let y_ek = full.y.view((k, 0), (m, k)).clone_owned();
    let v_bus = -y_ee.lu().solve(&(y_ek * e)).unwrap();
    for (i, att) in plant.attachments().iter().enumerate() {
        let row = full
            .labels
            .iter()
            .position(|l| *l == systems::plant::network::NodeLabel::Bus(att.bus))
            .unwrap();
        let expected = e[i] - Complex::new(0.0, att.x) * i_net[i];
        assert!((v_bus[row - k] - expected).norm() < 1e-11, "machine {i}");
    }
    let _ = x;
}

/// (8)–(11) are consistent derivatives of each other (lossless):
/// `∂P_ei/∂E'_i = I_qi`, `∂P_ei/∂δ_i = −Q_ei − E'_i² B_ii`, `∂Q_ei/∂E'_i = I_di − E'_i B_ii`.
#[test]
fn finite_difference_identities_of_the_network_equations() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let case = paper_case(3).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let plant = &study.plant;
    let op = plant.initialize(&study.setpoints).unwrap();
    let net = plant.reduce_intact().unwrap();
    let h = 1e-6;
    for _ in 0..20 {
        let x = random_state(&mut rng, &op, 2);
        let el = plant.electrical(&net, &x);
        for i in 0..2 {
            let bump = |k: usize, dv: f64| {
                let mut y = x.clone();
                y[i * STATES_PER_MACHINE + k] += dv;
                plant.electrical(&net, &y)[i]
            };
            let (ep, em) = (bump(2, h), bump(2, -h));
            let (dp, dm) = (bump(0, h), bump(0, -h));
            let e_i = MachineState::read(&x, i).e_q_prime;
            let b_ii = net.b[(i, i)];
            assert!(((ep.p_e - em.p_e) / (2.0 * h) - el[i].i_q).abs() < 1e-8);
            assert!(((dp.p_e - dm.p_e) / (2.0 * h) - (-el[i].q_e - e_i * e_i * b_ii)).abs() < 1e-8);
            assert!(((ep.q_e - em.q_e) / (2.0 * h) - (el[i].i_d - e_i * b_ii)).abs() < 1e-8);
        }
    }
}

/// Holds the flux: `E_f = E_q + S(E'_q)` from local measurements (`E'_q = P_e/I_q`), so
/// `E'_q' = 0` and the machine is the classical constant-EMF model.
struct HoldFlux {
    machine: MachineData,
    saturation: bool,
}

impl FieldController for HoldFlux {
    fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
        let e = m.p_e / m.i_q;
        e + (self.machine.x_d - self.machine.x_d_prime) * m.i_d
            + self.machine.saturation_value(e, self.saturation)
    }
}

/// Without damping or disturbance, with constant EMFs and constant P_m on a lossless
/// network, the transient energy
/// `V = Σ (H_i/ω0) ω_i² − Σ P_mi δ_i − Σ_{i<j} E_i E_j B_ij cos δ_ij − Σ_i Σ_s E_i V_s B_is cos(δ_i − θ_s)`
/// is a first integral: `∇V · f = 0` along the right-hand side (2).
#[test]
fn lossless_classical_model_conserves_transient_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let case = paper_case(1).unwrap();
    let mut machines = case.machines.clone();
    for m in &mut machines {
        m.d = 0.0;
        m.field_limits = FieldLimits::unlimited();
    }
    let plant = Plant::new(case.network.clone(), machines, case.omega0).unwrap();
    let op = plant.initialize(&case.setpoints).unwrap();
    // Fault-on network too: V is conserved for every fixed topology.
    let study = case.study(LineReading::Single).unwrap();
    let mut topo = Topology::intact();
    topo.fault_on(systems::plant::FaultId(0));
    for net in [
        plant.reduce_intact().unwrap(),
        plant.reduce(&topo, &study.scenario.faults).unwrap(),
    ] {
        let controls: Vec<_> = plant
            .machines()
            .iter()
            .map(|m| {
                MachineControl::excitation(
                    Box::new(HoldFlux {
                        machine: m.clone(),
                        saturation: plant.saturation_enabled(),
                    }),
                    Evaluation::Continuous,
                )
            })
            .collect();
        let energy = |x: &[f64]| {
            let mut v = 0.0;
            for (i, m) in plant.machines().iter().enumerate() {
                let s = MachineState::read(x, i);
                v += m.h / plant.omega0() * s.omega * s.omega - op.machines[i].p_m0 * s.delta;
            }
            let e = node_phasors(&net, x);
            for i in 0..2 {
                for j in (i + 1)..net.n_nodes() {
                    v -= e[i].norm() * e[j].norm() * net.b[(i, j)] * (e[i].arg() - e[j].arg()).cos();
                }
            }
            v
        };
        for _ in 0..10 {
            let x = random_state(&mut rng, &op, 2);
            let mut f = vec![0.0; x.len()];
            closed_loop_derivative(&plant, &net, &op, &controls, &[0.0, 0.0], 0.0, &x, &mut f).unwrap();
            for i in 0..2 {
                assert!(f[i * STATES_PER_MACHINE + 2].abs() < 1e-12, "flux must be held");
            }
            let h = 1e-5;
            let along = |s: f64| -> Vec<f64> { x.iter().zip(&f).map(|(a, b)| a + s * b).collect() };
            let dv = (energy(&along(h)) - energy(&along(-h))) / (2.0 * h);
            assert!(dv.abs() < 1e-7, "dV/dt = {dv:e}");
        }
    }
}

/// (62): with the inverse transform applied and saturation off, the electrical power obeys
/// `ΔP_e' = (1/T'd0)(v_f − ΔP_e) + γ_i` exactly, γ_i being the interconnection of (16)
/// computed from the full state. `dP_e/dt` here is a Richardson-extrapolated central
/// difference of `P_e` along the plant's own right-hand side.
#[test]
fn inverse_transform_62_linearizes_the_electrical_power() {
    linearizes_the_electrical_power(false);
}

/// The practical method's adapter (docs/theory.md §7) adds `T'd0 E'_q² B_ii ω` to `v_f` with
/// the intact network's `B_ii`: then `ΔP_e' = (1/T'd0)(v_f − ΔP_e) + γ_i + E'_qi² B_ii ω_i`,
/// and on the intact network the own-speed term `−E'_qi² B_ii ω_i` of γ_i is gone.
#[test]
fn the_own_speed_cancellation_adds_exactly_its_term() {
    linearizes_the_electrical_power(true);
}

fn linearizes_the_electrical_power(cancel_own_speed: bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for k in [1, 3] {
        let case = paper_case(k).unwrap();
        let study = case.study(LineReading::Single).unwrap();
        let mut machines = study.plant.machines().to_vec();
        for m in &mut machines {
            m.field_limits = FieldLimits::unlimited();
        }
        let plant = Plant::new(study.plant.network().clone(), machines, case.omega0)
            .unwrap()
            .with_saturation(false);
        let op = plant.initialize(&study.setpoints).unwrap();
        let file = systems::design_file::PAPER_EXCITATION.load().unwrap();
        let gains = file.printed_gains().expect("the paper's design file prints (94)");
        let intact = plant.reduce_intact().unwrap();
        let b_own = |i: usize| cancel_own_speed.then(|| intact.b[(i, i)]);
        let controls: Vec<_> = (0..2)
            .map(|i| {
                let adapter = ExcitationAdapter::new(
                    linear_excitation_law(gains[i].try_into().unwrap()),
                    &plant.machines()[i],
                    &op.machines[i],
                );
                let adapter = match b_own(i) {
                    Some(b) => adapter.cancelling_own_speed(b),
                    None => adapter,
                };
                MachineControl::excitation(Box::new(adapter), Evaluation::Continuous)
            })
            .collect();
        let mut topo = Topology::intact();
        topo.fault_on(systems::plant::FaultId(0));
        for net in [
            plant.reduce_intact().unwrap(),
            plant.reduce(&topo, &study.scenario.faults).unwrap(),
        ] {
            for _ in 0..10 {
                let x = random_state(&mut rng, &op, 2);
                let mut f = vec![0.0; x.len()];
                let rows = closed_loop_derivative(&plant, &net, &op, &controls, &[0.0, 0.0], 0.0, &x, &mut f)
                    .unwrap();
                let p_e = |s: f64| {
                    let y: Vec<f64> = x.iter().zip(&f).map(|(a, b)| a + s * b).collect();
                    plant.electrical(&net, &y)
                };
                let central = |h: f64, i: usize| (p_e(h)[i].p_e - p_e(-h)[i].p_e) / (2.0 * h);
                for i in 0..2 {
                    let h = 1e-3;
                    let dp_dt = (4.0 * central(h / 2.0, i) - central(h, i)) / 3.0;
                    let s = MachineState::read(&x, i);
                    let dev = [
                        s.delta - op.machines[i].delta0,
                        s.omega,
                        rows[i].p_e - op.machines[i].p_m0,
                    ];
                    let v_f = gains[i][0] * dev[0] + gains[i][1] * dev[1] + gains[i][2] * dev[2];
                    let own = b_own(i).map_or(0.0, |b| s.e_q_prime * s.e_q_prime * b * s.omega);
                    let predicted = (v_f - dev[2]) / plant.machines()[i].t_d0 + rows[i].gamma + own;
                    assert!(
                        (dp_dt - predicted).abs() < 1e-8,
                        "case {k} machine {i}: dP_e/dt = {dp_dt}, (1/T'd0)(v_f − ΔP_e) + γ = {predicted}"
                    );
                }
            }
        }
    }
}

/// `Plant::voltage_angle_sensitivities`, the closed form of `∂V_t/∂δ` at constant `P_e`, against
/// central differences of the plant's own (8)–(13) in `δ` and `E'_q`, at random states of
/// the lossy plant: `dV/dδ|_P = V_δ − V_E P_δ / P_E`.
#[test]
fn the_voltage_angle_sensitivity_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (plant, _) = lossy_plant();
    let net = plant.reduce_intact().unwrap();
    let op = plant.initialize(&paper_case(1).unwrap().setpoints).unwrap();
    for _ in 0..20 {
        let x = random_state(&mut rng, &op, plant.n_machines());
        let sensitivities = plant.voltage_angle_sensitivities(&net, &x, &plant.electrical(&net, &x));
        for i in 0..plant.n_machines() {
            let h = 1e-6;
            let at = |k: usize, dv: f64| {
                let mut y = x.clone();
                y[i * STATES_PER_MACHINE + k] += dv;
                let el = &plant.electrical(&net, &y)[i];
                (el.v_t, el.p_e)
            };
            let d = |k: usize| {
                let ((v1, p1), (v0, p0)) = (at(k, h), at(k, -h));
                ((v1 - v0) / (2.0 * h), (p1 - p0) / (2.0 * h))
            };
            let ((v_delta, p_delta), (v_e, p_e)) = (d(0), d(2));
            let fd = v_delta - v_e * p_delta / p_e;
            let exact = sensitivities[i];
            assert!(
                (exact - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                "machine {i}: closed form {exact}, finite differences {fd}"
            );
        }
    }
}

/// The plant keeps its last few Kron reductions: a cached network is exactly the one a fresh
/// reduction gives, also after other topologies have pushed it out of the cache and it is
/// reduced again.
#[test]
fn a_cached_reduction_is_the_reduction() {
    use systems::plant::network::{BusId, Fault, FaultId, reduce};
    let (plant, _) = lossy_plant();
    let buses = plant.network().buses();
    let faults: Vec<Fault> = (0..buses.len())
        .filter(|&k| matches!(buses[k].kind, systems::plant::BusKind::Transfer))
        .map(|k| Fault::at_bus(BusId(k)))
        .collect();
    // Every fault on its own and every line open on its own, each with the whole fault table
    // and (where no fault is on) without one, and the first fault of tables of one fault each:
    // more keys than the cache holds.
    let mut keys: Vec<(Topology, &[Fault])> = vec![(Topology::intact(), &[]), (Topology::intact(), &faults)];
    for k in 0..faults.len() {
        let mut t = Topology::intact();
        t.fault_on(FaultId(k));
        keys.push((t, &faults));
        // The same topology (fault 0 on) means another network with another fault table.
        let mut first = Topology::intact();
        first.fault_on(FaultId(0));
        keys.push((first, &faults[k..=k]));
    }
    for l in 0..plant.network().lines().len() {
        let mut t = Topology::intact();
        t.open(systems::plant::network::LineId(l));
        keys.push((t.clone(), &faults));
        keys.push((t, &[]));
    }
    assert!(keys.len() > 8, "{} keys", keys.len());
    for round in 0..2 {
        for (t, table) in &keys {
            let fresh = reduce(plant.network(), plant.attachments(), t, table).unwrap();
            assert_eq!(plant.reduce(t, table).unwrap(), fresh, "round {round}, {t:?}");
            assert_eq!(
                plant.reduce(t, table).unwrap(),
                fresh,
                "round {round}, {t:?} cached"
            );
        }
    }
}

/// Giving a plant other generators moves their attachments (a library machine hangs on its bus
/// through its own stator impedance), so the reductions it had cached are dropped.
#[test]
fn other_generators_drop_the_cached_reductions() {
    use systems::plant::network::reduce;
    let case = systems::cases::Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenarios/ieee39_full.toml"
    ))
    .unwrap();
    let detailed = systems::analysis::prepare(&case, LineReading::Single)
        .unwrap()
        .study
        .plant;
    let paper = Plant::new(
        detailed.network().clone(),
        detailed.machines().to_vec(),
        detailed.omega0(),
    )
    .unwrap();
    let intact = Topology::intact();
    let before = paper.reduce(&intact, &[]).unwrap();
    let swapped = paper.with_generators(detailed.generators().to_vec()).unwrap();
    let fresh = reduce(swapped.network(), swapped.attachments(), &intact, &[]).unwrap();
    assert_ne!(
        before, fresh,
        "the attachments changed nothing: the test tests nothing"
    );
    assert_eq!(swapped.reduce(&intact, &[]).unwrap(), fresh);
}

/// The valve stage of the loop in accelerating-power coordinates (docs/theory.md §9,
/// `AcceleratingValveAdapter`) on the paper's steam-valve plant, E'_q held (T'd0 = 1e9) and
/// the valve unlimited, at random states:
///
/// - it makes the servo a lag of `T_f` toward the opening: `ΔX_e' = (x_e* − ΔX_e)/T_f`;
/// - with the valve at the opening, `P_a' = −P_a/T_m + (K_m/T_m) v + h` where
///   `h = E'_qi² (B_ii − B_ii,intact) ω_i − Σ_{j≠i} E'_qi E'_qj (G_ij sin δ_ij − B_ij cos δ_ij) ω_j`:
///   the local parts of the accelerating power's rate are gone, on the intact network
///   entirely, on the fault-on network up to the change of the driving point, and what is
///   left is the other machines' speeds (the infinite bus has none), as the bound of
///   `SubsystemBounds::accelerating_power` says. `dP_e/dt` is a Richardson-extrapolated
///   central difference of `P_e` along the plant's own right-hand side.
#[test]
fn the_valve_stage_lags_the_valve_and_cancels_the_local_power_rate() {
    use systems::plant::AcceleratingValveAdapter;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let case = paper_case(4).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let mut machines = study.plant.machines().to_vec();
    for m in &mut machines {
        m.t_d0 = 1e9;
        m.valve_limits = systems::plant::ValveLimits::unlimited();
    }
    let plant = Plant::new(study.plant.network().clone(), machines, case.omega0).unwrap();
    let op = plant.initialize(&study.setpoints).unwrap();
    let intact = plant.reduce_intact().unwrap();
    let gains = [[-3.0, -5.0, -0.7], [-2.0, -4.0, -0.4]];
    let lag = [0.1, 0.35];
    let adapter = |i: usize| {
        let g = gains[i];
        let law = Box::new(move |x: &[f64; 3]| g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
        let m = &plant.machines()[i];
        AcceleratingValveAdapter::new(law, m, &op.machines[i], plant.omega0(), lag[i])
            .cancelling_own_speed(intact.b[(i, i)])
    };
    let controls: Vec<_> = (0..2)
        .map(|i| MachineControl::steam_valve(Box::new(adapter(i)), Evaluation::Continuous))
        .collect();
    let adapters: Vec<AcceleratingValveAdapter> = (0..2).map(adapter).collect();
    let mut topo = Topology::intact();
    topo.fault_on(systems::plant::FaultId(0));
    let fault_on = plant.reduce(&topo, &study.scenario.faults).unwrap();
    for net in [&intact, &fault_on] {
        for moving in 0..2 {
            for _ in 0..5 {
                let mut x = random_state(&mut rng, &op, 2);
                let rest = 1 - moving;
                x[moving * STATES_PER_MACHINE + 3] += rng.random_range(-0.3..0.3);
                let el = plant.electrical(net, &x);
                let m = plant.measurement(0.0, &x, &el, moving);
                let a = &adapters[moving];
                let opening = a.opening(&m);
                let k_xe = moving * STATES_PER_MACHINE + 4;
                let mut f = vec![0.0; x.len()];
                // Off the opening the valve lags toward it.
                x[k_xe] = op.machines[moving].x_e0 + opening + 0.2;
                closed_loop_derivative(&plant, net, &op, &controls, &[0.0, 0.0], 0.0, &x, &mut f).unwrap();
                let expected = (opening - (x[k_xe] - op.machines[moving].x_e0)) / lag[moving];
                assert!(
                    (f[k_xe] - expected).abs() < 1e-9,
                    "ΔX_e' = {}, (x_e* − ΔX_e)/T_f = {expected}",
                    f[k_xe]
                );
                // At the opening, the accelerating power's rate.
                x[k_xe] = op.machines[moving].x_e0 + opening;
                closed_loop_derivative(&plant, net, &op, &controls, &[0.0, 0.0], 0.0, &x, &mut f).unwrap();
                let p_e = |s: f64| {
                    let y: Vec<f64> = x.iter().zip(&f).map(|(a, b)| a + s * b).collect();
                    plant.electrical(net, &y)[moving].p_e
                };
                let central = |h: f64| (p_e(h) - p_e(-h)) / (2.0 * h);
                let h = 1e-3;
                let dp_e = (4.0 * central(h / 2.0) - central(h)) / 3.0;
                let dp_a = f[moving * STATES_PER_MACHINE + 3] - dp_e;
                let s = MachineState::read(&x, moving);
                let machine = &plant.machines()[moving];
                let dev = a.deviation(&m);
                let g = gains[moving];
                let v = g[0] * dev[0] + g[1] * dev[1] + g[2] * dev[2];
                let other = MachineState::read(&x, rest);
                let (i, j) = (moving, rest);
                let d_ij = s.delta - other.delta;
                let cross = s.e_q_prime
                    * other.e_q_prime
                    * (net.g[(i, j)] * d_ij.sin() - net.b[(i, j)] * d_ij.cos())
                    * other.omega;
                let left = s.e_q_prime * s.e_q_prime * (net.b[(i, i)] - intact.b[(i, i)]) * s.omega - cross;
                let predicted = -dev[2] / machine.t_m + machine.k_m / machine.t_m * v + left;
                assert!(
                    (dp_a - predicted).abs() < 1e-7,
                    "machine {moving}: P_a' = {dp_a}, −P_a/T_m + (K_m/T_m) v + E'² ΔB_ii ω = {predicted}"
                );
            }
        }
    }
}
