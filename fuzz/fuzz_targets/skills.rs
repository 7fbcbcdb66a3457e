#![no_main]
//! Fuzz target: the skills.json reader must never panic; whatever it accepts must write back
//! into the same library, and must give a PDDL domain that semskill's own parser reads back.
//!
//! "The same library": equal in every field, numbers to within a few units in the last place.
//! serde_json parses floats best-effort unless its `float_roundtrip` feature is on, so a
//! number can come back one ulp off (fuzz/regressions/skills/float-round-trip.json); that is
//! reported, and tolerated here so the target keeps looking for everything else.

use serde_json::Value;
use skill::{domain_from_library, Library};

/// Equal trees, numbers within 4 ulp (relative 8.9e-16), or both below 1e-300 apart.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => {
                x == y
                    || (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs())
                    || (x - y).abs() <= 1e-300
            }
            _ => x == y,
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .zip(y)
                    .all(|((kx, vx), (ky, vy))| kx == ky && same(vx, vy))
        }
        _ => a == b,
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let library = match Library::from_json_str(text) {
        Ok(library) => library,
        Err(err) => {
            assert!(
                err.to_string().starts_with("skills.json: "),
                "error without the file: {err}"
            );
            return;
        }
    };
    let written = library.to_json_string();
    let again = match Library::from_json_str(&written) {
        Ok(again) => again,
        Err(err) => panic!("written library rejected: {err}\n{written}"),
    };
    // Both trees from the values, not from text: exact where serialisation is exact.
    let tree = |lib: &Library| serde_json::to_value(lib).expect("a library serialises");
    assert!(
        same(&tree(&again), &tree(&library)),
        "library round trip:\n{written}"
    );
    // Accepted means usable: the domain may still be refused (two skills disagreeing on a
    // predicate's arity), but with an error, and what is built parses back.
    let vocab = semnet::Vocabulary::table3();
    if let Ok(domain) = domain_from_library(&library, &vocab, "fuzz") {
        let printed = pddl::print_domain(&domain);
        if let Err(err) = pddl::parse_domain(&printed, "domain.pddl") {
            panic!("generated domain rejected: {err}\n{printed}");
        }
    }
});
