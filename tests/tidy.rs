//! Keeps the project's registries in step: every diagnostic code has a section in
//! `docs/errors.md` and a fixture; each crate builds only against the stages before it; library
//! code leaves printing and the terminal to the CLI.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The front end's codes as registered, in `#[diagnostic(code(...))]` attributes of its one enum.
fn codes_front() -> Vec<String> {
    let source = read("crates/front/src/check/diagnostic.rs");
    source
        .split("code(")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .filter(|code| {
            code.starts_with(|c: char| c.is_ascii_lowercase())
                && code
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

#[test]
fn every_code_is_documented_and_has_a_fixture() {
    let codes = codes_front();
    assert!(codes.len() >= 20, "found only {codes:?}");
    let docs = read("docs/errors.md");
    let fixtures: Vec<String> = std::fs::read_dir(root().join("tests/data/fail"))
        .expect("fixture folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    let mut missing = Vec::new();
    for code in &codes {
        if !docs.contains(&format!("## `{code}`")) {
            missing.push(format!("docs/errors.md has no section `## `{code}``"));
        }
        let has_fixture = fixtures
            .iter()
            .any(|f| f == &format!("{code}.sec") || f.starts_with(&format!("{code}-")));
        // A file that cannot be read cannot be a fixture; tests/cli.rs covers it.
        if !has_fixture && code != "unreadable_file" {
            missing.push(format!("tests/data/fail has no `{code}.sec`"));
        }
    }
    for fixture in &fixtures {
        let code = fixture
            .trim_end_matches(".sec")
            .split('-')
            .next()
            .unwrap_or_default();
        if !codes.iter().any(|c| c == code) {
            missing.push(format!("tests/data/fail/{fixture} is named after no code"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

/// The `[dependencies]` of a manifest: the names of the crates it builds against (not its
/// dev-dependencies, which may reach further: a stage's tests can compile an ontology).
fn dependencies(manifest: &str) -> Vec<String> {
    let text = read(manifest);
    let mut in_deps = false;
    let mut names = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]" || line.ends_with(".dependencies]");
            in_deps &= !line.contains("dev-dependencies");
            continue;
        }
        if in_deps && !line.starts_with('#') {
            if let Some(name) = line.split(['=', '.']).next().map(str::trim) {
                if !name.is_empty() {
                    names.push(name.to_string());
                }
            }
        }
    }
    names
}

#[test]
fn each_crate_builds_only_against_the_stages_before_it() {
    // Architecture invariant (docs/architecture.md): the compiler holds imports to the declared
    // dependencies, so the declared dependencies are the architecture. The runtime must build
    // without the front end (pest), the CLI's crates (clap) and the generator.
    let secc_crates = [
        "secc-model",
        "secc-tables",
        "secc-front",
        "secc-geometry",
        "secc-runtime",
    ];
    let allowed: [(&str, &[&str]); 6] = [
        ("crates/model/Cargo.toml", &[]),
        ("crates/tables/Cargo.toml", &["secc-model"]),
        ("crates/front/Cargo.toml", &["secc-model"]),
        ("crates/geometry/Cargo.toml", &[]),
        (
            "crates/runtime/Cargo.toml",
            &["secc-model", "secc-tables", "secc-geometry"],
        ),
        ("xtask/Cargo.toml", &["secc-front", "secc-model"]),
    ];
    let mut wrong = Vec::new();
    for (manifest, may_use) in allowed {
        let deps = dependencies(manifest);
        for dep in &deps {
            if secc_crates.contains(&dep.as_str()) && !may_use.contains(&dep.as_str()) {
                wrong.push(format!("{manifest} depends on {dep}"));
            }
            let front_end_only = ["pest", "pest_derive", "clap", "lsp-server", "lsp-types"];
            if front_end_only.contains(&dep.as_str()) && manifest != "crates/front/Cargo.toml" {
                wrong.push(format!(
                    "{manifest} depends on {dep} (front end or CLI only)"
                ));
            }
        }
    }
    assert!(
        dependencies("crates/front/Cargo.toml").contains(&"pest".to_string()),
        "the manifest reader found no dependency of the front end"
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Every `.rs` file under `dir`, at any depth, sorted.
fn rust_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn library_code_never_prints_or_reads_the_terminal() {
    // Rendering and I/O decisions are the CLI's (docs/architecture.md): a library stage that
    // prints, or asks whether standard error is a terminal, cannot be used from a GUI or a
    // service. Reads every file of every crate, at any depth.
    let mut offenders = Vec::new();
    let crates = root().join("crates");
    let files = rust_files(&crates);
    assert!(
        files.len() > 50,
        "found only {} files under crates/",
        files.len()
    );
    for path in files {
        // Tests may print: a crate's integration tests (its `tests/`) and its unit tests.
        if path
            .strip_prefix(&crates)
            .is_ok_and(|p| p.iter().nth(1) == Some("tests".as_ref()))
        {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for (n, line) in code.lines().enumerate() {
            let line = line.split("//").next().unwrap_or("");
            let banned = [
                "println!",
                "eprintln!",
                "eprint!",
                "is_terminal",
                "NO_COLOR",
                "set_current_dir",
            ];
            if banned.iter().any(|b| line.contains(b)) {
                offenders.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(offenders.is_empty(), "{}", offenders.join("\n"));
}

/// The runtime's codes as registered: `code(...)` in the `#[diagnostic]` attributes of every
/// file of the runtime's crates and of the CLI (`src/cli/error.rs`), with the file.
fn runtime_codes() -> Vec<(String, std::path::PathBuf)> {
    let mut codes = Vec::new();
    for krate in [
        "crates/runtime",
        "crates/geometry",
        "crates/model",
        "src/cli",
    ] {
        for path in rust_files(&root().join(krate)) {
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            for rest in text.split("code(").skip(1) {
                let code = rest.split(')').next().unwrap_or_default();
                if code
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || "_:0123456789".contains(c))
                    && !code.is_empty()
                {
                    codes.push((code.to_string(), path.clone()));
                }
            }
        }
    }
    codes
}

/// Codes that cannot have a fixture, each with the reason.
const NO_FIXTURE: &[(&str, &str)] = &[
    (
        "cli_write_stdout",
        "a fixture cannot redirect standard output to a full disk; tests/cli.rs writes to /dev/full",
    ),
    (
        "cli_read_stdin",
        "the fixtures run with an empty standard input, which reads fine",
    ),
    (
        "cli_man_page",
        "rendering the manual page from secc's own clap definitions does not fail",
    ),
    (
        "scene_bad_spacing",
        "the CLI samples scenes at a fixed 5 mm; only Rust callers choose a spacing",
    ),
    (
        "scene_ragged_cloud",
        "the cloud readers give every point one label; only Rust callers can build a ragged cloud",
    ),
    (
        "scene_empty_segment",
        "the readers drop non-finite points and the CLI checks label names against the cloud first (a cloud code), so no label reaches Scene::from_cloud without points",
    ),
    // afford, plan, geometry: causes the checker or the CLI rules out before the library sees
    // them, or that only a Rust caller can give.
    (
        "afford_action_without_main",
        "the checker's `no_main` rejects such an ontology first",
    ),
    (
        "afford_role_not_bound",
        "the checker's `unbound_role` rejects such an ontology first",
    ),
    (
        "afford_unknown_action",
        "the CLI looks actions up by name; an out-of-range `ActionId` is a Rust caller's",
    ),
    (
        "plan_not_permitted",
        "`secc plan` and `secc report` print a verdict that is not permitted, and plan only permitted ones",
    ),
    (
        "plan_unbound_role",
        "the CLI plans only an engine verdict, which binds every role its action's primitives name",
    ),
    (
        "plan_unsupported_shapes",
        "every shape a scene file can give (box, sphere, cylinder, convex hull) is one parry answers for",
    ),
    (
        "plan_unknown_object",
        "the CLI verifies a plan only against the scene it was made for",
    ),
    (
        "plan_reasoner",
        "the CLI's planner runs the reasoner with its default configuration, on points sampled from validated shapes",
    ),
    (
        "plan_lwr_syntax",
        "lwr scripts are read only by `Plan::from_lwr`, which no command calls",
    ),
    (
        "plan_lwr_header",
        "lwr scripts are read only by `Plan::from_lwr`, which no command calls",
    ),
    (
        "plan_lwr_unbound",
        "lwr scripts are read only by `Plan::from_lwr`, which no command calls",
    ),
    (
        "plan_lwr_quaternion",
        "lwr scripts are read only by `Plan::from_lwr`, which no command calls",
    ),
    (
        "geometry_non_finite_point",
        "the cloud readers drop NaN and infinite points, and scene shapes are validated finite",
    ),
    (
        "cloud_unsupported_extension",
        "the CLI reads only `.pcd`, `.ply` and `.mcap` files as clouds (any other file is a scene \
         file), so only a library caller of `secc::cloud::read_path` meets it",
    ),
];

#[test]
fn every_runtime_code_is_unique_documented_and_has_a_fixture() {
    let codes = runtime_codes();
    assert!(
        codes.len() >= 50,
        "found only {} runtime codes",
        codes.len()
    );
    let front = codes_front();
    let docs = read("docs/errors.md");
    let fixtures: Vec<String> = std::fs::read_dir(root().join("tests/data/errors"))
        .expect("fixture folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|f| f.strip_suffix(".args").map(str::to_string))
        .collect();
    let mut wrong = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (code, path) in &codes {
        let at = path.strip_prefix(root()).unwrap_or(path).display();
        // One convention with the front end's: a bare snake_case word, the stage as its prefix.
        if code.contains("::") {
            wrong.push(format!(
                "{at}: `{code}`: write codes as bare snake_case (`scene_missing_field`)"
            ));
        }
        if !seen.insert(code.clone()) || front.contains(code) {
            wrong.push(format!("{at}: `{code}` is registered twice"));
        }
        if !docs.contains(&format!("## `{code}`")) {
            wrong.push(format!("{at}: docs/errors.md has no section `## `{code}``"));
        }
        let exempt = NO_FIXTURE.iter().any(|(c, _)| c == code);
        let has = fixtures
            .iter()
            .any(|f| f == code || f.starts_with(&format!("{code}-")));
        if !has && !exempt {
            wrong.push(format!("{at}: tests/data/errors has no `{code}.args`"));
        }
    }
    for fixture in &fixtures {
        let code = fixture.split('-').next().unwrap_or_default();
        if !seen.contains(code) {
            wrong.push(format!(
                "tests/data/errors/{fixture}.args is named after no code"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
