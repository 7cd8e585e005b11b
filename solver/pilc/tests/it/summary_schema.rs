//! `docs/summary.schema.json` is the JSON Schema of `summary.json`, generated from the very types
//! the writer serialises (`pilc::run_folder::Summary`): this test fails when they drift apart.
//! Regenerate with `PILC_WRITE_SCHEMA=1 cargo test -p pilc --test it summary_schema`. Real outputs
//! are validated against the file by `tests/python/test_run_folder.py`.

use pilc::run_folder::Summary;

#[test]
fn committed_schema_is_the_schema_of_the_types() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/summary.schema.json");
    let mut schema = schemars::schema_for!(Summary);
    schema.insert("title".into(), "summary.json of a pilc run folder".into());
    let text = serde_json::to_string_pretty(&schema).unwrap() + "\n";
    if std::env::var_os("PILC_WRITE_SCHEMA").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == text,
        "{} is not the schema of run_folder::Summary: regenerate it with \
         PILC_WRITE_SCHEMA=1 cargo test -p pilc --test it summary_schema",
        path.display()
    );
}
