//! Your own frames and commands → a model → its structure, with no
//! simulator: `cargo run -p dds --example own_data`.
use dds::domain::Domain;
use dds::learn::LearnerParams;
use dds::structure::Method;

fn main() {
    // A ring of 60 sensels; the alphabet is "turn left", "turn right",
    // "stay". Here the frames are made up; yours come from your robot.
    let d = Domain::new_1d(60, true);
    let scene = |t: f32| -> Vec<f32> {
        (0..60)
            .map(|i| ((i as f32 * 0.31 + t).sin() * 3.0 + (i as f32 * 0.07).cos()).abs())
            .collect()
    };
    let turn = [2i32, -2, 0]; // cells per step of each command
    let params = LearnerParams {
        search_radius: [0, 4],
        ..LearnerParams::default()
    };
    let mut learner = params.check(d, turn.len()).unwrap().learner();
    for k in 0..300 {
        let y0 = scene(k as f32 * 0.37);
        for (j, &s) in turn.iter().enumerate() {
            // y1[i] = y0[i + s]: the pull-back of command j.
            let y1: Vec<f32> = (0..60)
                .map(|i| y0[(i as i32 + s).rem_euclid(60) as usize])
                .collect();
            learner.update(j, &y0, &y1);
        }
    }
    let model = learner.finish().unwrap();
    let s = model.structure(Method::Paper, 4.0).unwrap();
    assert_eq!(s.null_commands, vec![2]);
    assert_eq!(s.reversible_pairs, vec![(0, 1)]);
    println!(
        "null commands {:?}, reversible pairs {:?}",
        s.null_commands, s.reversible_pairs
    );
}
