//! skills.json round trip: a library read back from what semskill wrote is the same library,
//! numbers exactly (the fuzzer's regression input: a value `learn` writes that serde_json's
//! default float parsing read back one ulp off).

use skill::Library;

#[test]
fn a_library_reads_back_exactly_what_was_written() {
    let text = include_str!("../../../fuzz/regressions/skills/float-round-trip.json");
    let library = Library::from_json_str(text).expect("the regression input is a valid library");
    let written = library.to_json_string().expect("writes");
    let again = Library::from_json_str(&written).expect("reads back");
    assert_eq!(again, library);
    assert_eq!(again.to_json_string().expect("writes"), written);
    assert!(
        text.contains("-4.33680868994202e-19"),
        "the input still holds the value that came back one ulp off"
    );
}
