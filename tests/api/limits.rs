//! Limits: the security headers on every kind of answer, the body limits without
//! Content-Length (chunked), and compressed bodies read decompressed within the same limits.

use std::io::{Read, Write};
use std::net::TcpStream;

use serde_json::{Value, json};

use crate::support::{TestApp, problem, spawn_app};

/// The policy the issue asks for, written out here independently of the server's constant.
const EXPECTED_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; \
    img-src 'self' data:; connect-src 'self'; object-src 'none'; base-uri 'none'; \
    frame-ancestors 'none'; form-action 'self'";

fn header(response: &reqwest::Response, name: &str) -> Option<String> {
    response
        .headers()
        .get(name)
        .map(|v| v.to_str().unwrap().to_string())
}

fn assert_security_headers(response: &reqwest::Response, what: &str) {
    for (name, value) in [
        ("content-security-policy", EXPECTED_POLICY),
        ("x-content-type-options", "nosniff"),
        ("x-frame-options", "DENY"),
        ("referrer-policy", "no-referrer"),
        ("cross-origin-opener-policy", "same-origin"),
    ] {
        assert_eq!(
            header(response, name).as_deref(),
            Some(value),
            "{what}: {name}"
        );
    }
}

/// The `<script>` tags of an HTML page, and whether any has inline code or any inline style.
fn inline_code(html: &str) -> Vec<String> {
    let mut found = Vec::new();
    let lower = html.to_ascii_lowercase();
    let mut rest = lower.as_str();
    while let Some(at) = rest.find("<script") {
        let tag_end = rest[at..].find('>').map(|e| at + e).unwrap();
        let tag = &rest[at..=tag_end];
        let close = rest[tag_end..]
            .find("</script>")
            .map(|c| tag_end + c)
            .unwrap();
        let content = rest[tag_end + 1..close].trim();
        if !tag.contains(" src=") || !content.is_empty() {
            found.push(format!("{tag}{content}"));
        }
        rest = &rest[close..];
    }
    if lower.contains("<style") {
        found.push("<style>".into());
    }
    if lower.contains(" style=") || lower.contains(" onload=") || lower.contains(" onclick=") {
        found.push("an inline style or handler attribute".into());
    }
    found
}

#[tokio::test]
async fn every_kind_of_answer_carries_the_security_headers() {
    let app = spawn_app().await;
    let json = app.get("/api/v1/patients").await;
    assert_eq!(json.status(), 200);
    assert_security_headers(&json, "a JSON answer");
    assert_eq!(header(&json, "cache-control").as_deref(), Some("no-store"));

    let error = app.get("/api/v1/patients/no-such-patient").await;
    assert_security_headers(&error, "a problem");
    assert_eq!(header(&error, "cache-control").as_deref(), Some("no-store"));
    problem(error, 404, "not-found").await;

    let no_route = app.get("/no/such/file.js").await;
    assert_security_headers(&no_route, "a 404 outside the API");
    problem(no_route, 404, "not-found").await;

    let style = app.get("/style.css").await;
    assert_eq!(style.status(), 200);
    assert_security_headers(&style, "a static file");
    assert!(
        header(&style, "content-type")
            .unwrap()
            .starts_with("text/css")
    );

    let page = app.get("/").await;
    assert_security_headers(&page, "the page");
    let html = page.text().await.unwrap();
    assert!(html.contains("href=\"/style.css\""), "{html}");
    assert_eq!(inline_code(&html), Vec::<String>::new(), "the page");

    let docs = app.get("/api/docs/").await;
    assert_eq!(docs.status(), 200);
    assert_security_headers(&docs, "Swagger UI");
    let html = docs.text().await.unwrap();
    assert!(html.contains("swagger-initializer.js"), "{html}");
    // Swagger UI works under the policy only if all its code is in files from here.
    assert_eq!(inline_code(&html), Vec::<String>::new(), "Swagger UI");
    let initializer = app.get("/api/docs/swagger-initializer.js").await;
    assert_eq!(initializer.status(), 200);
    assert_security_headers(&initializer, "Swagger UI's initializer");
    assert!(
        initializer
            .text()
            .await
            .unwrap()
            .contains("/api/openapi.json")
    );

    let document = app.get("/api/openapi.json").await;
    assert_eq!(document.status(), 200);
    assert_security_headers(&document, "the OpenAPI document");
}

#[test]
fn the_inline_code_finder_finds_inline_code() {
    assert_eq!(
        inline_code("<script src=\"a.js\"> </script><link rel=stylesheet href=x.css>"),
        Vec::<String>::new()
    );
    assert_eq!(inline_code("<script>alert(1)</script>").len(), 1);
    assert_eq!(inline_code("<style>p{}</style>").len(), 1);
    assert_eq!(inline_code("<p style=\"color:red\">").len(), 1);
}

/// Sends `total` bytes of `chunk` repeated as a chunked body (no Content-Length) over a raw
/// connection, stopping when the server stops reading, and returns the answer's status and
/// body. One chunk is in memory, whatever `total` is.
fn send_chunked(
    app: &TestApp,
    path: &str,
    content_type: &str,
    chunk: &[u8],
    total: usize,
) -> (u16, Value) {
    let mut stream = TcpStream::connect(app.address).unwrap();
    let mut reader = stream.try_clone().unwrap();
    let answer = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        // A reset after the answer is fine: what arrived before it is kept.
        let _ = reader.read_to_end(&mut bytes);
        bytes
    });
    let head = format!(
        "POST {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: {content_type}\r\n\
         Authorization: Bearer {}\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n",
        app.address, app.token
    );
    let mut sent = 0;
    let mut write = || -> std::io::Result<()> {
        stream.write_all(head.as_bytes())?;
        while sent < total {
            let n = chunk.len().min(total - sent);
            stream.write_all(format!("{n:x}\r\n").as_bytes())?;
            stream.write_all(&chunk[..n])?;
            stream.write_all(b"\r\n")?;
            sent += n;
        }
        stream.write_all(b"0\r\n\r\n")
    };
    // The server answers 413 and closes as soon as the limit is passed: writing then fails.
    let _ = write();
    let bytes = answer.join().unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let status: u16 = text
        .strip_prefix("HTTP/1.1 ")
        .and_then(|t| t.get(..3))
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no HTTP answer: {text:?}"));
    let (head, body) = text.split_once("\r\n\r\n").unwrap();
    if status >= 400 {
        assert!(
            head.to_ascii_lowercase()
                .contains("content-type: application/problem+json"),
            "{head}"
        );
    }
    (
        status,
        serde_json::from_str(body.trim()).unwrap_or(Value::Null),
    )
}

#[tokio::test(flavor = "multi_thread")]
async fn a_chunked_json_body_over_1_mib_is_413() {
    let app = spawn_app().await;
    // Spaces are valid JSON whitespace: the body is refused for its size alone.
    let chunk = vec![b' '; 64 * 1024];
    let path = "/api/v1/patients";
    let total = exofit::http::JSON_LIMIT + 1;
    let (status, body) =
        tokio::task::block_in_place(|| send_chunked(&app, path, "application/json", &chunk, total));
    assert_eq!(status, 413, "{body}");
    assert_eq!(body["type"], "urn:exofit:problem:payload-too-large");
    let list: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"], json!([]));
}

#[tokio::test(flavor = "multi_thread")]
async fn a_chunked_upload_over_64_mib_is_413() {
    let app = spawn_app().await;
    let session = app.create_session("P1").await;
    let chunk = vec![b'0'; 1024 * 1024];
    let path = format!("{session}/recordings?filename=big.csv");
    let total = exofit::http::RECORDING_LIMIT + 1;
    let (status, body) = tokio::task::block_in_place(|| {
        send_chunked(&app, &path, "application/octet-stream", &chunk, total)
    });
    assert_eq!(status, 413, "{body}");
    assert_eq!(body["type"], "urn:exofit:problem:payload-too-large");
    let list: Value = app.get_json(&format!("{session}/recordings")).await;
    assert_eq!(list["items"], json!([]));
}

#[tokio::test(flavor = "multi_thread")]
async fn a_chunked_body_within_the_limit_is_read() {
    let app = spawn_app().await;
    let body = br#"{"identifier": "P-chunked"}"#;
    let (status, answer) = tokio::task::block_in_place(|| {
        send_chunked(
            &app,
            "/api/v1/patients",
            "application/json",
            body,
            body.len(),
        )
    });
    assert_eq!(status, 201, "{answer}");
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(bytes).unwrap();
    encoder.finish().unwrap()
}

fn zlib(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(bytes).unwrap();
    encoder.finish().unwrap()
}

async fn post_encoded(
    app: &TestApp,
    path: &str,
    content_type: &str,
    encoding: &str,
    body: Vec<u8>,
) -> reqwest::Response {
    app.client
        .post(app.url(path))
        .header("content-type", content_type)
        .header("content-encoding", encoding)
        .body(body)
        .send()
        .await
        .unwrap()
}

#[tokio::test]
async fn gzip_and_deflate_bodies_are_read_decompressed() {
    let app = spawn_app().await;
    let created = post_encoded(
        &app,
        "/api/v1/patients",
        "application/json",
        "gzip",
        gzip(br#"{"identifier": "P-gzip", "height_m": 1.6}"#),
    )
    .await;
    assert_eq!(created.status(), 201);
    let created: Value = created.json().await.unwrap();
    assert_eq!(created["identifier"], "P-gzip");
    assert_eq!(created["height_m"], 1.6);
    let created = post_encoded(
        &app,
        "/api/v1/patients",
        "application/json",
        "deflate",
        zlib(br#"{"identifier": "P-deflate"}"#),
    )
    .await;
    assert_eq!(created.status(), 201);
    // A recording: its stored bytes are the file, not its transport coding.
    let session = app.create_session("P1").await;
    let winter = std::fs::read(crate::support::fixture("winter2009/sagittal_angles.csv")).unwrap();
    let uploaded = post_encoded(
        &app,
        &format!(
            "{session}/recordings?filename=w.csv&map=hip_flex_filt6Hz_deg%3Dhip_flexion_right\
             &map=knee_flex_filt6Hz_deg%3Dknee_flexion_right"
        ),
        "text/csv",
        "gzip",
        gzip(&winter),
    )
    .await;
    assert_eq!(uploaded.status(), 201);
    let uploaded: Value = uploaded.json().await.unwrap();
    let file = app
        .get(&format!(
            "/api/v1/recordings/{}/file",
            uploaded["id"].as_str().unwrap()
        ))
        .await
        .bytes()
        .await
        .unwrap();
    assert_eq!(file.to_vec(), winter);
}

#[tokio::test]
async fn a_small_compressed_body_that_expands_beyond_the_limit_is_413() {
    let app = spawn_app().await;
    // 2 MiB of JSON (over the 1 MiB limit) in a few KiB of gzip.
    let mut json = br#"{"identifier": "P-bomb", "notes": ""#.to_vec();
    json.extend(std::iter::repeat_n(b'a', 2 << 20));
    json.extend(br#""}"#);
    let bomb = gzip(&json);
    assert!(bomb.len() < 16 << 10, "{}", bomb.len());
    let answer = post_encoded(&app, "/api/v1/patients", "application/json", "gzip", bomb).await;
    problem(answer, 413, "payload-too-large").await;
    // 65 MiB of recording (over the 64 MiB limit) in well under 1 MiB of gzip.
    let session = app.create_session("P2").await;
    let bomb = gzip(&vec![b'0'; 65 << 20]);
    assert!(bomb.len() < 1 << 20, "{}", bomb.len());
    let answer = post_encoded(
        &app,
        &format!("{session}/recordings?filename=bomb.csv"),
        "text/csv",
        "gzip",
        bomb,
    )
    .await;
    problem(answer, 413, "payload-too-large").await;
    let list: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(list["items"].as_array().unwrap().len(), 1, "{list}");
}

#[tokio::test]
async fn another_content_coding_is_415() {
    let app = spawn_app().await;
    for encoding in ["br", "zstd", "compress"] {
        let answer = post_encoded(
            &app,
            "/api/v1/patients",
            "application/json",
            encoding,
            b"\x1f\x8b".to_vec(),
        )
        .await;
        problem(answer, 415, "unsupported-media-type").await;
    }
    // `identity` is no coding: read as usual.
    let answer = post_encoded(
        &app,
        "/api/v1/patients",
        "application/json",
        "identity",
        br#"{"identifier": "P3"}"#.to_vec(),
    )
    .await;
    assert_eq!(answer.status(), 201);
}
