//! The obstacle task's learning-curve figure (report/obstacle_reach.md): for each training run
//! directory given, the median final tip error of the last 100 training episodes (stochastic
//! policy, every env), against the episode count, one line per run. Each DIR's
//! `learning_curve.csv` is read, or its `learning_curve.csv.gz` (the report's runs).
//!
//! cargo run --release --example obstacle_figures -- OUT.png DIR [DIR ...]

use softrod::report::{Figure, Scale, Series};

fn curve(dir: &str) -> Result<Vec<(f64, f64)>, Box<dyn std::error::Error>> {
    let text = softrod::io::read_text_or_gz(format!("{dir}/learning_curve.csv"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty learning curve")?.split(',').collect();
    let col = header.iter().position(|h| *h == "final_tip_error").ok_or("no final_tip_error column")?;
    let errors: Vec<f64> = lines.map(|l| l.split(',').nth(col).ok_or("short row")?.parse::<f64>().map_err(|e| e.to_string())).collect::<Result<_, _>>()?;
    let window = 100;
    Ok((window..=errors.len())
        .step_by(20)
        .map(|i| {
            let mut w = errors[i - window..i].to_vec();
            w.sort_by(f64::total_cmp);
            (i as f64, 1e3 * 0.5 * (w[window / 2 - 1] + w[window / 2]))
        })
        .collect())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (out, dirs) = args.split_first().ok_or("usage: obstacle_figures OUT.png DIR [DIR ...]")?;
    let mut fig = Figure::new("obstacle task: training", "training episode", "final tip error, median of the last 100 episodes (mm)").with_scales(Scale::Linear, Scale::Log);
    for d in dirs {
        let name = std::path::Path::new(d).file_name().map_or(d.clone(), |n| n.to_string_lossy().into_owned());
        fig = fig.with(Series::line(name, curve(d)?));
    }
    fig.save_png(out)?;
    println!("wrote {out}");
    Ok(())
}
