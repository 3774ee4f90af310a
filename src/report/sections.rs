//! Markdown sections shared by generated reports: one report's section carried into another
//! (the goal-conditioned and the Elastica benchmark tables into REPORT.md), replaced in place
//! when it is already there.

/// `doc` with the section that starts at the line `heading` (up to the next heading of the same
/// or a higher level) replaced by `section` (which starts with `heading`); appended at the end
/// when `doc` has no such section.
pub fn splice(doc: &str, heading: &str, section: &str) -> String {
    let level = heading.chars().take_while(|&c| c == '#').count();
    let Some(start) = doc.lines().position(|l| l.trim_end() == heading) else {
        let sep = if doc.ends_with('\n') { "\n" } else { "\n\n" };
        return format!("{doc}{sep}{}\n", section.trim_end());
    };
    let lines: Vec<&str> = doc.lines().collect();
    let end = lines[start + 1..]
        .iter()
        .position(|l| {
            let h = l.chars().take_while(|&c| c == '#').count();
            h > 0 && h <= level && l.chars().nth(h) == Some(' ')
        })
        .map_or(lines.len(), |p| start + 1 + p);
    let mut out: Vec<String> = lines[..start].iter().map(|s| s.to_string()).collect();
    out.push(section.trim_end().to_string());
    if end < lines.len() {
        out.push(String::new());
    }
    out.extend(lines[end..].iter().map(|s| s.to_string()));
    out.join("\n") + "\n"
}

/// The heading of the goal-conditioned section of REPORT.md.
pub const GOAL_HEADING: &str = "### One policy for every target";

/// REPORT.md's goal-conditioned section from `report/goal_conditioned.md`: its table and figure
/// lines under [`GOAL_HEADING`], with the command that makes them.
pub fn goal_section(goal_md: &str) -> String {
    carried(GOAL_HEADING, "From [goal_conditioned.md](goal_conditioned.md) (`cargo run --release --example goal_conditioned -- --checkpoint report/goal_conditioned/policy.ckpt.gz`; the policy: `softrod train --config configs/goal_reaching.yaml`).", goal_md)
}

/// The heading of the Elastica benchmark's section of REPORT.md.
pub const ELASTICA_HEADING: &str = "### The Elastica RL benchmark as the paper's code ran it";

/// REPORT.md's Elastica benchmark section from `report/elastica_benchmark.md` (written by
/// `python/benchmarks/elastica_original_curves.py`): its table and figure lines.
pub fn elastica_section(md: &str) -> String {
    carried(ELASTICA_HEADING, "From [elastica_benchmark.md](elastica_benchmark.md): softrod's PPO1 (Stable-Baselines 2's defaults, batch 16000, the paper's budgets: 10 M steps for cases 1-2, 0.5 M for case 3, 1 M for case 4) on `softrod/ElasticaArm{Tracking,Reach,Obstacle,ObstacleRandom}Original-v0` beside the paper's released PPO1 logs, 5 seeds each (cases 3-4 also with the control points at 0.4 and 0.9 of the arm, where the code of the logs' time had them: `--knots 0.4,0.9`), final score = mean return of the last 50 training episodes, no selection; softrod's wall times on AMD Zen 5, two runs at a time on 2 cores, the paper's as its logs record them (`cargo run --release --example elastica_benchmark -- --case original_tracking --batch 16000 --timesteps 10000000 --seed K`; the table and figure: `python python/benchmarks/elastica_original_curves.py RUNS REPO report/elastica_original_curves.png --table report/elastica_benchmark.md`; the cross-check against the paper's code: `validation/REPORT.md`).", md)
}

/// The pointer to the work beyond the thesis closing REPORT.md (its own commands, not rerun by
/// reproduce_thesis).
pub const BEYOND_THE_THESIS: &str = "\n\n## Beyond the thesis\n\nGravity, mounting and model uncertainty: trained policies on the nominal model, with gravity on and on 100 randomised models (final error median / p90), policies retrained with gravity and with domain randomisation, and the open-loop optimum under gravity: [robustness.md](robustness.md) (`cargo run --release --example robustness`). The reachable workspace with and without gravity: ![workspace](workspace_gravity.png) (`cargo run --release --example workspace`). The gravity model's verification (PyElastica runs, self-weight cantilever, buckling): `validation/REPORT.md`.\n\nIs softrod's PPO faithful to Stable-Baselines3? SB3's PPO trained on the Python package's `softrod.ThesisEnv` against softrod's own PPO, seeds 0-4 each, thesis and tuned recipes: [sb3_vs_softrod.md](sb3_vs_softrod.md) (`python/benchmarks/sb3_compare.sh`).\n\nOne policy for every target: a goal-conditioned policy (`configs/goal_reaching.yaml`) against the Jacobian and inverse-model baselines on the 100 held-out targets and 20 held-out moving-target paths: [goal_conditioned.md](goal_conditioned.md) (`cargo run --release --example goal_conditioned -- --checkpoint RUN/final.ckpt`).\n\nThe field's benchmark: the Elastica RL benchmark's soft arm (Naughton et al. 2021), its four cases as its Gymnasium port runs them and as the paper's own code ran them, each checked step by step against that code, and PPO trained beside the paper's released curves: [docs/elastica_benchmark.md](../docs/elastica_benchmark.md).\n";

/// The report with its closing sections rebuilt: [`BEYOND_THE_THESIS`], then the carried
/// goal-conditioned and Elastica sections from their own reports in `dir`, when they exist.
pub fn close_report(md: &str, dir: &str) -> String {
    let mut md = splice(md, "## Beyond the thesis", BEYOND_THE_THESIS.trim_start());
    if let Ok(goal) = std::fs::read_to_string(format!("{dir}/goal_conditioned.md")) {
        md = splice(&md, GOAL_HEADING, &goal_section(&goal));
    }
    if let Ok(e) = std::fs::read_to_string(format!("{dir}/elastica_benchmark.md")) {
        md = splice(&md, ELASTICA_HEADING, &elastica_section(&e));
    }
    md
}

/// `heading`, a line of where it comes from, and the table and figure lines of `md`.
fn carried(heading: &str, intro: &str, md: &str) -> String {
    let mut s = format!("{heading}\n\n{intro}\n\n");
    let keep: Vec<&str> = md.lines().filter(|l| l.starts_with('|') || l.starts_with("![")).collect();
    for (i, l) in keep.iter().enumerate() {
        if i > 0 && l.starts_with("![") && keep[i - 1].starts_with('|') {
            s.push('\n');
        }
        s.push_str(l);
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_or_appends_one_section() {
        let doc = "# R\n\n## A\n\na\n\n### G\n\nold\n\n## B\n\nb\n";
        let out = splice(doc, "### G", "### G\n\nnew\n");
        assert_eq!(out, "# R\n\n## A\n\na\n\n### G\n\nnew\n\n## B\n\nb\n");
        assert_eq!(splice(&out, "### G", "### G\n\nnew\n"), out, "idempotent");
        assert_eq!(splice("# R\n", "### G", "### G\n\nx"), "# R\n\n### G\n\nx\n");
        let tail = splice("# R\n\n### G\n\nold\n", "### G", "### G\n\nnew");
        assert_eq!(tail, "# R\n\n### G\n\nnew\n");
    }

    #[test]
    fn goal_section_keeps_the_table_and_figures() {
        let md = "# Goal\n\nGenerated by x.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![f](f.png)\n\nHow: y.\n";
        let s = goal_section(md);
        assert!(s.starts_with(GOAL_HEADING));
        assert!(s.contains("| a | b |\n|---|---|\n| 1 | 2 |\n\n![f](f.png)\n"));
        assert!(!s.contains("How: y."));
    }

    #[test]
    fn close_report_rebuilds_the_closing_sections_once() {
        let dir = std::env::temp_dir().join(format!("softrod-close-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("goal_conditioned.md"), "# G\n\n| g |\n").unwrap();
        std::fs::write(dir.join("elastica_benchmark.md"), "# E\n\n| e |\n\n![c](c.png)\n").unwrap();
        let d = dir.to_str().unwrap();
        let md = close_report("# R\n\n| r |\n", d);
        let at = |h: &str| md.find(h).unwrap_or_else(|| panic!("no {h} in {md}"));
        assert!(at("| r |") < at("## Beyond the thesis") && at("## Beyond the thesis") < at(GOAL_HEADING) && at(GOAL_HEADING) < at(ELASTICA_HEADING));
        assert!(md.contains("| g |") && md.contains("| e |\n\n![c](c.png)"));
        assert_eq!(close_report(&md, d), md, "idempotent");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
