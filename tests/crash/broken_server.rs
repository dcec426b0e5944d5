//! The self-check's server process: this test binary run again with only
//! [`serve_acking_before_commit`] selected, serving a store that answers every write before
//! committing it (`Store::acknowledging_before_commit_for_crash_test`, a library call that
//! `exofit serve` never makes). It logs "listening on http://ADDR/" as `exofit serve` does,
//! and serves until it is killed.

use exofit::http::AppConfig;
use exofit::store::Store;

/// The test's name as the test binary's filter wants it.
pub const TEST_NAME: &str = "broken_server::serve_acking_before_commit";
/// The database file, set by the harness; without it the test does nothing.
pub const DB_VARIABLE: &str = "EXOFIT_CRASH_TEST_BROKEN_DB";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "the crash test's self-check runs it as its broken server process"]
async fn serve_acking_before_commit() {
    let Some(db) = std::env::var_os(DB_VARIABLE) else {
        eprintln!("{DB_VARIABLE} is not set: nothing to serve (the self-check sets it)");
        return;
    };
    let store = Store::open(std::path::Path::new(&db))
        .await
        .expect("the store opens")
        .acknowledging_before_commit_for_crash_test();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    eprintln!("listening on http://{}/", listener.local_addr().unwrap());
    let config = AppConfig {
        web_dir: crate::server::repository().join("web"),
        ..AppConfig::default()
    };
    exofit::serve::serve(listener, store, &config, std::future::pending())
        .await
        .unwrap();
}
