//! Writes the seeds of every target (or of the targets named on the command line) into
//! `<dir>/<target>/seed-<i>`; `dir` is the first argument.

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: seed_corpus DIR [TARGET…]");
        std::process::exit(2);
    };
    let names: Vec<String> = args.collect();
    for t in sensorkit_fuzz::TARGETS.iter().filter(|t| names.is_empty() || names.iter().any(|n| n == t.name)) {
        let folder = std::path::Path::new(&dir).join(t.name);
        std::fs::create_dir_all(&folder).expect("the corpus folder can be created");
        let seeds = sensorkit_fuzz::seeds::seeds(t.name);
        for (i, s) in seeds.iter().enumerate() {
            std::fs::write(folder.join(format!("seed-{i}")), s).expect("a seed can be written");
        }
        println!("{}: {} seeds", t.name, seeds.len());
    }
}
