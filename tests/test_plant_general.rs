//! The plant is not limited to Fig. 1: three machines, two infinite buses at different
//! angles, a meshed network with a load-free transfer bus, a fault at a bus, a breaker
//! sequence on another line.

use systems::cases::paper_case;
use systems::plant::{
    EventAction, Fault, LineData, MachineControl, MachineData, NetworkBuilder, Plant, Scenario, Setpoint,
    SimOptions, closed_loop_derivative, simulate,
};

fn three_machines() -> (Plant, Vec<Setpoint>, Scenario) {
    let template: MachineData = paper_case(1).unwrap().machines[0].clone();
    let mut nb = NetworkBuilder::new();
    let b: Vec<_> = ["1", "2", "3", "hub"]
        .iter()
        .map(|n| nb.add_bus(*n).unwrap())
        .collect();
    let west = nb.add_infinite_bus("west", 1.0, 0.0).unwrap();
    let east = nb.add_infinite_bus("east", 1.02, 8f64.to_radians()).unwrap();
    let lines = [
        ("1-hub", b[0], b[3], 0.3),
        ("2-hub", b[1], b[3], 0.35),
        ("3-hub", b[2], b[3], 0.25),
        ("hub-west", b[3], west, 0.4),
        ("hub-west/2", b[3], west, 0.4),
        ("3-east", b[2], east, 0.5),
        ("1-2", b[0], b[1], 0.6),
    ];
    let mut ids = Vec::new();
    for (name, from, to, x) in lines {
        ids.push(nb.add_line(LineData::reactance(name, from, to, x)).unwrap());
    }
    let machines: Vec<MachineData> = (0..3)
        .map(|i| MachineData {
            name: format!("g{}", i + 1),
            bus: b[i],
            h: 3.0 + i as f64,
            ..template.clone()
        })
        .collect();
    let plant = Plant::new(nb.build().unwrap(), machines, 314.159).unwrap();
    let setpoints = vec![
        Setpoint { p_m: 0.7, v_t: 1.0 },
        Setpoint { p_m: 0.5, v_t: 1.01 },
        Setpoint { p_m: 0.6, v_t: 1.0 },
    ];
    let mut sc = Scenario::new(3.0);
    let f = sc.add_fault(Fault::at_bus(b[3]));
    sc.at(0.1, EventAction::FaultOn(f));
    sc.at(0.18, EventAction::FaultOff(f));
    sc.at(0.18, EventAction::OpenLine(ids[4]));
    sc.at(1.5, EventAction::CloseLine(ids[4]));
    (plant, setpoints, sc)
}

#[test]
fn three_machines_two_infinite_buses() {
    let (plant, setpoints, sc) = three_machines();
    let op = plant.initialize(&setpoints).unwrap();
    let net = plant.reduce_intact().unwrap();
    assert_eq!(net.n_nodes(), 5);
    let open: Vec<_> = (0..3).map(|_| MachineControl::open_loop()).collect();
    let mut dx = vec![0.0; plant.n_states()];
    closed_loop_derivative(&plant, &net, &op, &open, &[0.0; 3], 0.0, &op.state, &mut dx).unwrap();
    assert!(dx.iter().all(|v| v.abs() < 1e-10), "{dx:?}");
    for (m, sp) in op.machines.iter().zip(&setpoints) {
        assert!((m.p_e0 - sp.p_m).abs() < 1e-12 && (m.v_t0 - sp.v_t).abs() < 1e-12);
    }
    let run = simulate(&plant, &op, &open, &sc, &SimOptions::default()).unwrap();
    assert!(run.is_stable(), "{:?}", run.outcome);
    // The bolted fault at the hub cuts every machine off from the western source; each one
    // accelerates while it lasts.
    let k = run.trace.t.iter().position(|&t| t >= 0.18).unwrap();
    assert!(run.trace.machines.iter().all(|m| m.omega[k] > 0.0));
}
