#![no_main]
//! Fuzz target: the skills.json reader must never panic; whatever it accepts must write back
//! into the same library, and must give a PDDL domain that semskill's own parser reads back.
//!
//! "The same library": equal in every field, numbers exactly (serde_json's `float_roundtrip`
//! is on workspace-wide since this target found a number coming back one ulp off:
//! fuzz/regressions/skills/float-round-trip.json).

use skill::{domain_from_library, Library};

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
    // A library read from JSON holds only finite numbers, so it always writes.
    let written = library
        .to_json_string()
        .expect("an accepted library writes back");
    let again = match Library::from_json_str(&written) {
        Ok(again) => again,
        Err(err) => panic!("written library rejected: {err}\n{written}"),
    };
    assert!(again == library, "library round trip:\n{written}");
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
