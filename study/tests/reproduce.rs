//! End-to-end tests of `wmr-study reproduce` against the packaged FMU.

mod common;

use common::{study, study_ok};

#[test]
fn reproduce_writes_tables_series_figures_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("results");
    study_ok(&[
        "reproduce",
        "--out",
        out_dir.to_str().unwrap(),
        "--max-iterations",
        "3",
        "--budget",
        "40",
        "--robust-budget",
        "30",
        "--quiet",
    ]);
    for file in [
        "report.md",
        "index.html",
        "tables/table1_circle.md",
        "tables/table2_spiral.csv",
        "tables/table3_parabolic.csv",
        "tables/summary.csv",
        "series/circle_backstepping.csv",
        "series/spiral_scheme1.csv",
        "series/parabolic_paper_scheme1_gains.csv",
        "figures/circle_errors.svg",
        "figures/spiral_trajectory.svg",
        "figures/parabolic_torques.svg",
        "figures/fig8_position_errors.svg",
        "figures/fig9_velocities_settling.svg",
        "figures/fig10_torques.svg",
        "logs/circle_iterations.csv",
        "logs/spiral_cmaes.csv",
        "logs/parabolic_multistart.csv",
        "tables/global.md",
        "tables/global.csv",
        "series/circle_global_scheme.csv",
        "series/spiral_robust.csv",
        "tables/robustness.csv",
        "figures/parabolic_robustness.svg",
        "logs/circle_robust_iterations.csv",
        "logs/spiral_robust_cmaes.csv",
        "tables/paths.md",
        "tables/paths.csv",
        "figures/path_figure-eight.svg",
        "figures/path_lane-change.svg",
        "figures/path_warehouse.svg",
        "series/path_warehouse_circle_scheme1_gains.csv",
        "logs/lane-change_iterations.csv",
        "logs/figure-eight_cmaes.csv",
    ] {
        let path = out_dir.join(file);
        assert!(path.is_file(), "{} missing", path.display());
    }
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(report.contains("Table 1: circle"));
    assert!(report.contains("Why the numbers differ from the paper"));
    assert!(report.contains("figures/fig10_torques.svg"));
    let html = std::fs::read_to_string(out_dir.join("index.html")).unwrap();
    assert!(html.contains("<img src=\"figures/circle_errors.svg\""));
    let svg = std::fs::read_to_string(out_dir.join("figures/circle_errors.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("<text"),
        "text is SVG <text>"
    );
    let table = std::fs::read_to_string(out_dir.join("tables/table1_circle.csv")).unwrap();
    assert!(table.contains("Backstepping,paper,0.706,0.062,0.871,3.504,0.1,678.668,1069.739,17.05"));
    assert!(table.contains("Paper's scheme 1 gains (reference),ours,"));
    assert!(table.contains("Global scheme,ours,"));
    // Scheme 2 both ways: the grid search's and the paper's rounding, each beside the paper.
    assert!(table.contains("Optimal scheme 2,ours,"));
    // The label holds a comma, so the CSV quotes it.
    assert!(table.contains("\"Optimal scheme 2 (rounded, as the paper)\",ours,"));
    assert!(table.contains("\"Optimal scheme 2 (rounded, as the paper)\",paper,0.744,"));
    let summary = std::fs::read_to_string(out_dir.join("tables/summary.csv")).unwrap();
    assert!(
        summary.contains("\ncircle,scheme2,model_based,"),
        "{summary}"
    );
    assert!(
        summary.contains("\ncircle,scheme2_rounded,model_based,"),
        "{summary}"
    );
    for line in summary
        .lines()
        .filter(|l| l.split(',').nth(1) == Some("scheme2"))
    {
        let cells: Vec<&str> = line.split(',').collect();
        // settled, keeps_limits
        assert_eq!((cells[16], cells[18]), ("true", "true"), "{line}");
    }
    assert!(report.contains("the best point of the 0.1 grid that keeps every limit"));
    assert!(report.contains("rounded as the paper"));
    assert!(report.contains("## Global methods"));
    assert!(report.contains("global scheme against the paper"));
    let global = std::fs::read_to_string(out_dir.join("tables/global.csv")).unwrap();
    assert!(global.starts_with("scenario,method,settling_time"));
    // Gradient, multi-start, CMA-ES, the global scheme and the paper, per scenario.
    assert_eq!(global.lines().count(), 1 + 3 * 5, "{global}");

    // The robust scheme: in the summary, and every model-based scheme in the robustness table.
    assert!(
        summary.contains("\nparabolic,robust,model_based,"),
        "{summary}"
    );
    assert!(report.contains("## Gains for a real robot"));

    // Your own paths: the three example paths with the circle's gains and limits, each a
    // table and a trajectory figure whose legend stands beside the plot.
    assert!(report.contains("## Your own paths"));
    assert!(report.contains("figures/path_warehouse.svg"));
    let paths = std::fs::read_to_string(out_dir.join("tables/paths.csv")).unwrap();
    let rows: Vec<Vec<&str>> = paths
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3 * 3, "{paths}");
    for name in ["figure-eight", "lane-change", "warehouse"] {
        let row = |scheme: &str| rows.iter().find(|r| r[0] == name && r[1] == scheme);
        let circle = row("circle_scheme1_gains").unwrap_or_else(|| panic!("{name}: {paths}"));
        assert_eq!(
            &circle[2..7],
            [
                "2.662004181965706",
                "8.846506030156295",
                "11.49758173762747",
                "0.329043268812957",
                "1.551636615967679"
            ]
        );
        // A tuned scheme, where one was found, keeps the circle's 2 N·m.
        for scheme in ["gradient", "global_scheme"] {
            let r = row(scheme).unwrap_or_else(|| panic!("{name} {scheme}: {paths}"));
            if r[2].is_empty() {
                continue;
            }
            let tau: [f64; 2] = [r[9].parse().unwrap(), r[10].parse().unwrap()];
            assert!(
                tau[0] <= 2.0 && tau[1] <= 2.0 && r[11] == "true",
                "{name} {scheme}: {paths}"
            );
        }
    }
    for figure in [
        "figures/path_lane-change.svg",
        "figures/circle_trajectory.svg",
    ] {
        let svg = std::fs::read_to_string(out_dir.join(figure)).unwrap();
        // The plot is 820 px wide; every legend label lies right of it.
        let label = svg
            .find("\nReference\n")
            .unwrap_or_else(|| panic!("{figure}"));
        let x = &svg[svg[..label].rfind("<text x=\"").unwrap() + 9..];
        let x: u32 = x[..x.find('"').unwrap()].parse().unwrap();
        assert!(x > 820, "{figure}: legend at x = {x}");
    }
    assert!(report.contains("figures/circle_robustness.svg"));
    let robustness = std::fs::read_to_string(out_dir.join("tables/robustness.csv")).unwrap();
    assert!(
        robustness.starts_with("scenario,scheme,k1,"),
        "{robustness}"
    );
    let bounds = wmr_tuner::bounds::Bounds::default();
    for line in robustness.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 13, "{line}");
        // Plants keeping the limits are counts out of 25 and 81 (sensors in the default set).
        let kept: usize = cells[9].parse().unwrap();
        let held_out: usize = cells[11].parse().unwrap();
        assert!(kept <= 25 && held_out <= 81, "{line}");
        if cells[1] == "robust" {
            assert_eq!(
                kept, 25,
                "the robust scheme keeps every tuning plant: {line}"
            );
        }
        // Every tuned scheme, the robust one first, stays within the default bounds (no gain
        // above 100); the paper's and the default gains are given, not tuned.
        if !["model_based", "paper_scheme1_gains"].contains(&cells[1]) {
            let gains: Vec<f64> = cells[2..7].iter().map(|c| c.parse().unwrap()).collect();
            assert!(
                bounds.contain(&gains.try_into().unwrap()),
                "{} exceeds its bounds {bounds:?}: {line}",
                cells[1]
            );
        }
    }
}

#[test]
fn the_html_page_has_every_table_and_escapes_its_text() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("results");
    let stdout = study_ok(&[
        "reproduce",
        "--out",
        out_dir.to_str().unwrap(),
        "--max-iterations",
        "2",
        "--budget",
        "20",
        "--robust-budget",
        "20",
        "--threads",
        "1",
        "--quiet",
    ]);
    // The count printed is the files on disk, logs included.
    let on_disk = count_files(&out_dir);
    assert!(
        stdout.contains(&format!("wrote {on_disk} files under")),
        "{on_disk} files on disk: {stdout}"
    );
    let html = std::fs::read_to_string(out_dir.join("index.html")).unwrap();
    // Per scenario: the comparison, the details, the global methods' and the robustness
    // table; per example path its table.
    assert_eq!(html.matches("<table>").count(), 12 + 3, "{html}");
    assert!(html.contains("<tr class=\"diff\"><td></td><td>ours − paper</td>"));
    assert!(html.contains("<h2 id=\"why-the-numbers-differ-from-the-paper\">"));
    assert!(html.contains("<a href=\"#why-the-numbers-differ-from-the-paper\">"));
    assert!(html.contains("Paper&#39;s scheme 1 gains (reference)"));
    assert!(!html.contains("**"), "Markdown left unrendered in the HTML");
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(
        report.contains("| Backstepping | ours | 0.706 |"),
        "{report}"
    );
    assert!(report.contains("|  | ours − paper | "), "{report}");
    // The CSV names the scheme on every row and keeps full precision.
    let table = std::fs::read_to_string(out_dir.join("tables/table3_parabolic.csv")).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(
        rows[0],
        "scheme,source,x_em,y_em,theta_em,v_m,w_m,tau1ma,tau2ma,t_s"
    );
    assert!(rows[2].starts_with("Backstepping,paper,0.706,0.07,0.871,3.496,0.01,"));
    assert!(rows[3].starts_with("Backstepping,difference,"));
    let summary = std::fs::read_to_string(out_dir.join("tables/summary.csv")).unwrap();
    assert!(
        summary.lines().skip(1).all(|l| l.split(',').count() == 20),
        "{summary}"
    );
    // A field holding a comma is quoted.
    let global = std::fs::read_to_string(out_dir.join("tables/global.csv")).unwrap();
    assert!(
        global.contains(",\"multi-start (budget 20, seed 1)\","),
        "{global}"
    );
}

fn count_files(dir: &std::path::Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| {
            let path = entry.unwrap().path();
            if path.is_dir() {
                count_files(&path)
            } else {
                1
            }
        })
        .sum()
}

#[test]
fn reproduce_without_an_fmu_says_how_to_build_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = study(&[
        "--fmu",
        "/nonexistent/WmrTracking.fmu",
        "reproduce",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cargo xtask bundle"), "{stderr}");
}

#[test]
fn usage_errors_exit_with_two() {
    for args in [&["reproduce", "--budget", "0"][..], &["optimize"][..]] {
        let out = study(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}
