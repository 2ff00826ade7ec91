//! `forage run --record/--html`, `forage view` and `forage snapshot` as a user meets them.

use std::path::PathBuf;
use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-view-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn run_records_a_replay_and_a_page_that_view_reads() {
    let d = dir();
    let (rec, html) = (d.join("e1.frg"), d.join("e1.html"));
    let o = forage(&[
        "run",
        "e1-homogeneous",
        "--record",
        rec.to_str().unwrap(),
        "--record-every",
        "5",
        "--html",
        html.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("Delivered:            20 / 20"), "{}", text(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<canvas id=\"arena\">") && !page.contains("{{DATA}}"));
    assert!(
        !page.contains("http://") && !page.contains("https://"),
        "the page loads nothing"
    );
    let o = forage(&[
        "view",
        rec.to_str().unwrap(),
        "--html",
        d.join("again.html").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("20/20 pucks delivered"), "{}", text(&o));
    // No temporary files left beside the outputs.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(left.is_empty());
}

#[test]
fn view_refuses_a_truncated_replay_clearly() {
    let d = dir();
    let rec = d.join("cut.frg");
    assert!(
        forage(&["run", "e1-homogeneous", "--record", rec.to_str().unwrap()])
            .status
            .success()
    );
    let b = std::fs::read(&rec).unwrap();
    std::fs::write(&rec, &b[..b.len() / 2]).unwrap();
    let o = forage(&["view", rec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        e.starts_with(&format!("error: {}: truncated", rec.display())),
        "{e}"
    );
    let o = forage(&["view", "Cargo.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("not a forage replay"), "{}", text(&o));
}

#[test]
fn snapshot_writes_svg_png_and_gif() {
    let d = dir();
    for (ext, magic) in [("svg", &b"<svg"[..]), ("png", &b"\x89PNG"[..])] {
        let out = d.join(format!("t30.{ext}"));
        let o = forage(&[
            "snapshot",
            "e4-homogeneous",
            "--at",
            "30",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(std::fs::read(&out).unwrap().starts_with(magic));
    }
    let out = d.join("e1.gif");
    let o = forage(&[
        "snapshot",
        "e1-homogeneous",
        "--gif",
        "--at",
        "20",
        "--frames",
        "5",
        "--width",
        "200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read(&out).unwrap().starts_with(b"GIF89a"));
    let o = forage(&[
        "snapshot",
        "e4-homogeneous",
        "--out",
        d.join("x.jpg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains(".svg, .png or .gif"), "{}", text(&o));
    let o = forage(&[
        "run",
        "e1-homogeneous",
        "--record",
        "x.frg",
        "--record-every",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
