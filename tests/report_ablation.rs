//! The ablation variants differ from `adaptive.yaw` in exactly the one μ adaptation they remove.
//!
//! The comparison in `yawc report` is only fair if each variant is adaptive with one thing
//! switched off, so this compares the checked IR of each variant with adaptive's, part by part.

use std::path::Path;

use serde_json::Value;

fn ir_of(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).expect("strategy files are readable");
    let strategy = yawc_dsl::compile(&text).expect("strategy files check cleanly");
    let mut value = serde_json::to_value(strategy).expect("the IR serialises");
    let object = value.as_object_mut().expect("a strategy is an object");
    object.remove("name");
    object.remove("description");
    value
}

/// The paths (`stage` or `stage.field`) at which two IR values differ, to depth two.
fn differing_parts(a: &Value, b: &Value) -> Vec<String> {
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return vec!["<root>".into()];
    };
    let mut parts = Vec::new();
    for (key, left) in a {
        let right = &b[key];
        if left == right {
            continue;
        }
        let nested = match (left, right) {
            (Value::Object(l), Value::Object(r)) => Some((l, r)),
            _ => None,
        };
        // Allocation is an externally tagged enum: look one level into its payload.
        let nested = nested.map(|(l, r)| match (l.get("Optimal"), r.get("Optimal")) {
            (Some(Value::Object(l)), Some(Value::Object(r))) => (l, r),
            _ => (l, r),
        });
        match nested {
            Some((l, r)) => {
                for (field, value) in l {
                    if r.get(field) != Some(value) {
                        parts.push(format!("{key}.{field}"));
                    }
                }
            }
            None => parts.push(key.clone()),
        }
    }
    parts.sort();
    parts
}

#[test]
fn each_ablation_removes_exactly_one_adaptation() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies");
    let adaptive = ir_of(&root.join("adaptive.yaw"));
    let expected: [(&str, &[&str]); 4] = [
        (
            "no-mu-limits",
            &["reference.sideslip_limit", "reference.yaw_rate_limit"],
        ),
        ("no-correction", &["yaw_moment.correction"]),
        (
            "equal-weights",
            &["allocation.friction_in_cost", "allocation.weights"],
        ),
        (
            "constant-priority",
            &["allocation.demand_weight", "allocation.xi"],
        ),
    ];
    for (name, parts) in expected {
        let variant = ir_of(&root.join("ablation").join(format!("{name}.yaw")));
        assert_eq!(differing_parts(&adaptive, &variant), parts, "{name}.yaw");
    }
}

#[test]
fn the_ablation_directory_holds_exactly_the_checked_variants() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies/ablation");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("strategies/ablation exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaw"))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "constant-priority.yaw",
            "equal-weights.yaw",
            "no-correction.yaw",
            "no-mu-limits.yaw"
        ]
    );
}
