//! `/healthz`, `/readyz`, the request id.

use serde_json::Value;

use crate::support::spawn_app;

#[tokio::test]
async fn healthz_answers_and_readyz_reports_the_database_ready() {
    let app = spawn_app().await;
    let health = app.get("/healthz").await;
    assert_eq!(health.status(), 200);
    let ready = app.get("/readyz").await;
    assert_eq!(ready.status(), 200);
    let body: Value = ready.json().await.unwrap();
    assert_eq!(body["status"], "ready");
    let version = body["sqlite_version"].as_str().unwrap();
    assert!(version.starts_with("3."), "{version}");
}

#[tokio::test]
async fn every_response_carries_a_request_id_and_a_given_one_is_returned() {
    let app = spawn_app().await;
    let made = app.get("/healthz").await;
    let id = made.headers()["x-request-id"].to_str().unwrap().to_string();
    assert_eq!(id.len(), 36, "{id}");
    let other = app.get("/healthz").await;
    assert_ne!(other.headers()["x-request-id"], id.as_str());
    // Errors too.
    let given = app
        .get_with_request_id("/api/v1/nowhere", "trace-me-42")
        .await;
    assert_eq!(given.status(), 404);
    assert_eq!(given.headers()["x-request-id"], "trace-me-42");
}

#[tokio::test]
async fn readyz_is_a_503_problem_when_a_migration_is_not_applied() {
    let app = crate::support::spawn_app().await;
    let db = app.dir.path().join("exofit.db");
    // Another connection forgets the first migration behind the server's back.
    let pool = sqlx::SqlitePool::connect(&format!("sqlite:{}", db.display()))
        .await
        .unwrap();
    sqlx::query("DELETE FROM _sqlx_migrations WHERE version = 1")
        .execute(&pool)
        .await
        .unwrap();
    pool.close().await;
    let body = crate::support::problem(app.get("/readyz").await, 503, "unavailable").await;
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("migrations not applied: 1 initial"),
        "{detail}"
    );
    // The process itself is still up.
    assert_eq!(app.get("/healthz").await.status(), 200);
}

#[tokio::test]
async fn the_root_serves_the_page_its_files_and_a_link_to_the_api_docs() {
    let app = spawn_app().await;
    let page = app.get("/").await;
    assert_eq!(page.status(), 200);
    assert!(
        page.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/html")
    );
    let html = page.text().await.unwrap();
    assert!(html.contains("href=\"/api/docs/\""), "{html}");
    assert_eq!(app.get("/api/docs/").await.status(), 200);
    // Every stylesheet and script the page names is served, with its type (a module served
    // as anything but JavaScript does not run).
    for (file, kind) in [
        ("/js/app.js", "text/javascript"),
        ("/style.css", "text/css"),
        ("/vendor/uplot/uPlot.min.css", "text/css"),
        ("/print.css", "text/css"),
    ] {
        assert!(html.contains(&format!("\"{file}\"")), "{file} in {html}");
        let answer = app.get(file).await;
        assert_eq!(answer.status(), 200, "{file}");
        let served = answer.headers()["content-type"]
            .to_str()
            .unwrap()
            .to_string();
        assert!(served.starts_with(kind), "{file}: {served}");
    }
}
