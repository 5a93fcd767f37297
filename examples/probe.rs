use diffeolab::experiment::{check, pipeline};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut exp = match check::load_experiment(std::path::Path::new(&args[1])) {
        Ok(check::Experiment::Single(s)) => *s,
        Ok(_) => panic!("single only"),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2)
        }
    };
    if let Some(s) = args.get(2) {
        exp.seed = s.parse().unwrap();
    }
    if let Some(d) = args.get(3) {
        exp.duration_s = d.parse().unwrap();
        exp.frames = (exp.duration_s * exp.scenario.rate_hz) as u64;
    }
    let t = std::time::Instant::now();
    let o = pipeline::run(&exp, |_| {}).unwrap();
    println!(
        "time {:.2}s learn {:.2} struct {:.3} stats {:?} contacts {}",
        t.elapsed().as_secs_f64(),
        o.learn_seconds,
        o.structure_seconds,
        o.tuple_stats,
        o.contacts
    );
    let n = exp.alphabet.len();
    println!("counts {:?}", o.counts);
    print!("ident_raw:");
    for j in 0..n {
        print!(" {:?}={:.3}", exp.alphabet[j], o.tables.identity_raw[j]);
    }
    println!();
    println!("D_cmd:");
    for j in 0..n {
        print!("{:>10?}", exp.alphabet[j]);
        for k in 0..n {
            print!(" {:5.2}", o.tables.distance[j][k]);
        }
        println!();
    }
    println!("A_cmd:");
    for j in 0..n {
        print!("{:>10?}", exp.alphabet[j]);
        for k in 0..n {
            print!(" {:5.2}", o.tables.anti_distance[j][k]);
        }
        println!();
    }
    println!(
        "found {:?}\nexpected {:?}\nmatch {}",
        o.structure, exp.expected, o.matches_expected
    );
}
