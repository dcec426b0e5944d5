//! Accounts over HTTP: sign-in and its cookies, sign-out, the password change that ends the
//! other sessions, inactivity expiry, the one-time setup link, the admin API of users and
//! tokens, the sign-in limits (429 with Retry-After), the password policy, the first start's
//! setup link, the demo data's credentials, and what sign-in leaves in its response's
//! extensions for the audit trail.
//!
//! Every request here goes through a client without credentials (`TestApp::anonymous`) and
//! sends its own (a session cookie with its CSRF token, or a Bearer token), so the tests hold
//! with or without the harness's default credentials. Users are made through the store, as
//! `exofit user add` would (`TestApp::add_user`).

use std::time::Duration;

use axum::body::Body;
use exofit::access::{Actor, Principal, Role};
use exofit::accounts::password;
use exofit::http::AppConfig;
use exofit::http::middleware::audit::SignInName;
use exofit::http::middleware::sign_in_limit::SignInLimits;
use exofit::store::{ClinicId, Store};
use reqwest::StatusCode;
use serde_json::{Value, json};
use tower::ServiceExt;

use crate::support::{
    SignedIn, client_with, error_fields, problem, set_cookie, sorted_error_fields, spawn_app,
    spawn_app_in, spawn_app_with, strings_of, validation,
};

const ALICE_PASSWORD: &str = "alice's long passphrase";
const NEW_PASSWORD: &str = "a different long passphrase";

#[tokio::test]
async fn sign_in_sets_the_two_cookies_and_me_knows_the_user() {
    let app = spawn_app().await;
    let clinic = ClinicId::default_clinic();
    let id = app.add_user("alice", Role::Clinician, ALICE_PASSWORD).await;

    // The name in another letter case finds the user.
    let response = app.sign_in_response("Alice", ALICE_PASSWORD).await;
    assert_eq!(response.status(), StatusCode::OK);
    let session = set_cookie(&response, "exofit_session").unwrap();
    assert!(session.has("HttpOnly") && session.has("SameSite=Strict") && session.has("Path=/"));
    assert!(!session.has("Secure"), "{session:?}");
    assert_eq!(session.value.len(), 43);
    let csrf = set_cookie(&response, "exofit_csrf").unwrap();
    assert!(csrf.has("SameSite=Strict") && csrf.has("Path=/"));
    assert!(!csrf.has("HttpOnly"), "the page reads it: {csrf:?}");
    assert_ne!(csrf.value, session.value);
    let body: Value = response.json().await.unwrap();
    assert_eq!(
        body,
        json!({"user": {"id": id, "name": "alice"}, "role": "clinician",
               "clinic": {"id": clinic.0, "name": "Default clinic"},
               "csrf_token": csrf.value})
    );

    let session = SignedIn {
        session: session.value,
        csrf_token: csrf.value,
    };
    let response = app.me(&session).await;
    assert_eq!(response.status(), StatusCode::OK);
    let body: Value = response.json().await.unwrap();
    assert_eq!(
        body,
        json!({"kind": "user", "id": id, "name": "alice", "role": "clinician",
               "clinic": {"id": clinic.0, "name": "Default clinic"}})
    );
}

#[tokio::test]
async fn behind_https_the_cookies_are_secure() {
    let config = AppConfig {
        secure_cookies: true,
        ..AppConfig::default()
    };
    let app = spawn_app_with(config).await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    let response = app.sign_in_response("alice", ALICE_PASSWORD).await;
    assert!(
        set_cookie(&response, "exofit_session")
            .unwrap()
            .has("Secure")
    );
    assert!(set_cookie(&response, "exofit_csrf").unwrap().has("Secure"));
}

#[tokio::test]
async fn a_wrong_password_and_an_unknown_name_get_the_same_401() {
    let app = spawn_app().await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    let mut bodies = Vec::new();
    for (name, pw) in [("alice", "not her passphrase"), ("nobody", ALICE_PASSWORD)] {
        let response = app.sign_in_response(name, pw).await;
        assert!(set_cookie(&response, "exofit_session").is_none());
        assert_eq!(
            response.headers().get("www-authenticate").unwrap(),
            "Bearer"
        );
        bodies.push(problem(response, 401, "unauthenticated").await);
    }
    assert_eq!(bodies[0], bodies[1]);
    // Missing fields and unknown ones are 422, each named.
    let response = app
        .anonymous()
        .post(app.url("/api/v1/auth/sign-in"))
        .json(&json!({"name": "alice", "pasword": "x"}))
        .send()
        .await
        .unwrap();
    let body = validation(response).await;
    assert_eq!(error_fields(&body), ["pasword", "password"]);
    // Without credentials, me is 401.
    let response = app.get_anonymously("/api/v1/auth/me").await;
    problem(response, 401, "unauthenticated").await;
}

#[tokio::test]
async fn sign_out_ends_the_session_and_clears_the_cookies() {
    let app = spawn_app().await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    let session = app.sign_in("alice", ALICE_PASSWORD).await;

    // Without the CSRF token, a change made with the cookie is refused.
    let response = app
        .anonymous()
        .post(app.url("/api/v1/auth/sign-out"))
        .header("cookie", format!("exofit_session={}", session.session))
        .send()
        .await
        .unwrap();
    problem(response, 403, "csrf").await;
    assert_eq!(app.me(&session).await.status(), StatusCode::OK);

    let response = session
        .send(app.anonymous().post(app.url("/api/v1/auth/sign-out")))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::NO_CONTENT);
    for name in ["exofit_session", "exofit_csrf"] {
        let cleared = set_cookie(&response, name).unwrap();
        assert_eq!(cleared.value, "");
        assert!(cleared.has("Max-Age=0"), "{cleared:?}");
    }
    problem(app.me(&session).await, 401, "unauthenticated").await;
}

#[tokio::test]
async fn changing_the_password_ends_the_other_sessions() {
    let app = spawn_app().await;
    app.add_user("alice", Role::Clinician, ALICE_PASSWORD).await;
    let this = app.sign_in("alice", ALICE_PASSWORD).await;
    let other = app.sign_in("alice", ALICE_PASSWORD).await;
    let change = |current: &str, new: &str| {
        this.send(app.anonymous().post(app.url("/api/v1/auth/password")))
            .json(&json!({"current_password": current, "new_password": new}))
            .send()
    };

    let body = validation(change("wrong", NEW_PASSWORD).await.unwrap()).await;
    assert_eq!(error_fields(&body), ["current_password"]);
    for (weak, code) in [
        ("short", "too_short"),
        ("1q2w3e4r5t6y", "common"),
        ("PASSWORD1234", "common"),
    ] {
        let body = validation(change(ALICE_PASSWORD, weak).await.unwrap()).await;
        assert_eq!(error_fields(&body), ["new_password"]);
        assert_eq!(body["errors"][0]["code"], code, "{weak}: {body}");
    }
    assert_eq!(app.me(&other).await.status(), StatusCode::OK);

    let response = change(ALICE_PASSWORD, NEW_PASSWORD).await.unwrap();
    assert_eq!(response.status(), StatusCode::NO_CONTENT);
    assert_eq!(app.me(&this).await.status(), StatusCode::OK);
    problem(app.me(&other).await, 401, "unauthenticated").await;
    problem(
        app.sign_in_response("alice", ALICE_PASSWORD).await,
        401,
        "unauthenticated",
    )
    .await;
    app.sign_in("alice", NEW_PASSWORD).await;
}

#[tokio::test]
async fn a_session_unused_longer_than_the_inactivity_limit_ends() {
    // The sessions' clock is moved by hand: no wait.
    let clock = exofit::clock::ManualClock::default();
    let config = AppConfig {
        session_idle: Duration::from_secs(1),
        clock: clock.shared(),
        ..AppConfig::default()
    };
    let app = spawn_app_with(config).await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    let session = app.sign_in("alice", ALICE_PASSWORD).await;
    assert_eq!(app.me(&session).await.status(), StatusCode::OK);
    clock.advance(Duration::from_millis(1500));
    problem(app.me(&session).await, 401, "unauthenticated").await;
}

#[tokio::test]
async fn a_setup_link_makes_one_admin_once() {
    let app = spawn_app().await;
    let clinic = ClinicId::default_clinic();
    let token = exofit::serve::setup_link_if_no_admin(&app.store)
        .await
        .unwrap()
        .expect("no admin yet: a link");
    let setup = |body: Value| {
        app.anonymous()
            .post(app.url("/api/v1/auth/setup"))
            .json(&body)
            .send()
    };
    // A weak password is refused and leaves the link usable.
    let body = validation(
        setup(json!({"setup_token": token, "name": "root", "password": "password1234"}))
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(error_fields(&body), ["password"]);
    // An unknown link is 401.
    let response = setup(json!({"setup_token": "x".repeat(43), "name": "root",
                                "password": "the admin's long passphrase"}))
    .await
    .unwrap();
    problem(response, 401, "unauthenticated").await;

    let response = setup(json!({"setup_token": token, "name": "root",
                                "password": "the admin's long passphrase"}))
    .await
    .unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let session = SignedIn::from_answer(response).await;
    let me: Value = app.me(&session).await.json().await.unwrap();
    assert_eq!(
        (me["name"].as_str(), me["role"].as_str()),
        (Some("root"), Some("admin"))
    );
    assert_eq!(me["clinic"]["id"], clinic.0.as_str());

    // Once only.
    let response = setup(json!({"setup_token": token, "name": "root2",
                                "password": "the admin's long passphrase"}))
    .await
    .unwrap();
    problem(response, 401, "unauthenticated").await;
    // An admin exists: no new link.
    assert_eq!(
        exofit::serve::setup_link_if_no_admin(&app.store)
            .await
            .unwrap(),
        None
    );
    app.sign_in("root", "the admin's long passphrase").await;
}

#[tokio::test]
async fn a_newer_setup_link_retires_the_older() {
    let app = spawn_app().await;
    let older = exofit::serve::setup_link_if_no_admin(&app.store)
        .await
        .unwrap()
        .unwrap();
    let newer = exofit::serve::setup_link_if_no_admin(&app.store)
        .await
        .unwrap()
        .unwrap();
    for (token, status) in [(older, 401), (newer, 200)] {
        let response = app
            .anonymous()
            .post(app.url("/api/v1/auth/setup"))
            .json(
                &json!({"setup_token": token, "name": format!("admin{status}"),
                          "password": "the admin's long passphrase"}),
            )
            .send()
            .await
            .unwrap();
        assert_eq!(response.status().as_u16(), status);
    }
}

#[tokio::test]
async fn admins_manage_users_and_tokens() {
    let app = spawn_app().await;
    app.add_user("root", Role::Admin, "the admin's long passphrase")
        .await;
    app.add_user("carol", Role::Clinician, ALICE_PASSWORD).await;
    let admin = app.sign_in("root", "the admin's long passphrase").await;
    let post = |path: &str, body: Value| {
        admin
            .send(app.anonymous().post(app.url(path)))
            .json(&body)
            .send()
    };

    let response = post(
        "/api/v1/users",
        json!({"name": "bob", "role": "viewer", "password": "bob's long passphrase"}),
    )
    .await
    .unwrap();
    assert_eq!(response.status(), StatusCode::CREATED);
    let bob: Value = response.json().await.unwrap();
    assert_eq!(
        (bob["name"].as_str(), bob["role"].as_str()),
        (Some("bob"), Some("viewer"))
    );
    assert!(bob.get("password_hash").is_none());
    app.sign_in("bob", "bob's long passphrase").await;
    // Taken names (any case), weak passwords, bad roles and unknown fields are refused.
    let response = post(
        "/api/v1/users",
        json!({"name": "BOB", "role": "viewer", "password": "bob's long passphrase"}),
    )
    .await
    .unwrap();
    problem(response, 409, "conflict").await;
    let response = post(
        "/api/v1/users",
        json!({"name": "dave", "role": "root", "password": "qwerty123456", "x": 1}),
    )
    .await
    .unwrap();
    let body = validation(response).await;
    let fields = sorted_error_fields(&body);
    assert_eq!(fields, ["password", "role", "x"]);

    let users: Value = admin
        .send(app.anonymous().get(app.url("/api/v1/users")))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let names: Vec<&str> = strings_of(&users["items"], "name");
    assert_eq!(names, ["root", "carol", "bob"]);

    // A token: its secret once, then usable, listed without it, revoked.
    let response = post(
        "/api/v1/tokens",
        json!({"name": "lab import", "role": "clinician", "expires_days": 30}),
    )
    .await
    .unwrap();
    assert_eq!(response.status(), StatusCode::CREATED);
    let created: Value = response.json().await.unwrap();
    let secret = created["secret"].as_str().unwrap().to_string();
    assert!(secret.starts_with("exo_") && secret.len() == 47, "{secret}");
    let id = created["token"]["id"].as_str().unwrap().to_string();
    assert!(created["token"]["expires_at"].is_string());
    let as_token = || {
        app.anonymous()
            .get(app.url("/api/v1/auth/me"))
            .bearer_auth(&secret)
            .send()
    };
    let me: Value = as_token().await.unwrap().json().await.unwrap();
    assert_eq!(
        (me["kind"].as_str(), me["id"].as_str(), me["role"].as_str()),
        (Some("token"), Some(id.as_str()), Some("clinician"))
    );
    let listed = admin
        .send(app.anonymous().get(app.url("/api/v1/tokens")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        listed.contains(&id) && !listed.contains(&secret[4..]),
        "{listed}"
    );
    let response = post(
        "/api/v1/tokens",
        json!({"name": "x", "role": "viewer", "expires_days": 0}),
    )
    .await
    .unwrap();
    assert_eq!(error_fields(&validation(response).await), ["expires_days"]);

    let revoke = |id: String| {
        admin
            .send(
                app.anonymous()
                    .delete(app.url(&format!("/api/v1/tokens/{id}"))),
            )
            .send()
    };
    assert_eq!(
        revoke(id.clone()).await.unwrap().status(),
        StatusCode::NO_CONTENT
    );
    problem(as_token().await.unwrap(), 401, "unauthenticated").await;
    problem(
        revoke("no-such-token".into()).await.unwrap(),
        404,
        "not-found",
    )
    .await;

    // A clinician is not an admin.
    let carol = app.sign_in("carol", ALICE_PASSWORD).await;
    let response = carol
        .send(app.anonymous().get(app.url("/api/v1/users")))
        .send()
        .await
        .unwrap();
    problem(response, 403, "forbidden").await;
}

#[tokio::test]
async fn repeated_failures_for_a_name_answer_429_with_retry_after() {
    let app = spawn_app().await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    app.add_user("bob", Role::Viewer, ALICE_PASSWORD).await;

    // Four failures, a success (which resets the name's count), then five more failures.
    for _ in 0..4 {
        assert_eq!(app.sign_in_response("bob", "wrong").await.status(), 401);
    }
    app.sign_in("bob", ALICE_PASSWORD).await;
    for _ in 0..5 {
        assert_eq!(app.sign_in_response("alice", "wrong").await.status(), 401);
    }
    assert_eq!(app.sign_in_response("bob", "wrong").await.status(), 401);
    // Now even the right password waits, in any letter case.
    let response = app.sign_in_response("ALICE", ALICE_PASSWORD).await;
    let retry: u64 = response.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!((1..=900).contains(&retry), "{retry}");
    problem(response, 429, "too-many-requests").await;
    // Other names are not held up.
    app.sign_in("bob", ALICE_PASSWORD).await;
}

#[tokio::test]
async fn repeated_failures_from_an_address_answer_429() {
    let config = AppConfig {
        sign_in_limits: SignInLimits {
            per_name: 100,
            per_address: 3,
            ..SignInLimits::default()
        },
        ..AppConfig::default()
    };
    let app = spawn_app_with(config).await;
    app.add_user("alice", Role::Viewer, ALICE_PASSWORD).await;
    for name in ["a", "b", "c"] {
        assert_eq!(app.sign_in_response(name, "wrong").await.status(), 401);
    }
    let response = app.sign_in_response("alice", ALICE_PASSWORD).await;
    assert!(response.headers().contains_key("retry-after"));
    problem(response, 429, "too-many-requests").await;
}

/// The audit trail's hand-over (CONTRACT9 interface 4), through the router in process (which
/// has no client address: the limits count names only).
#[tokio::test]
async fn sign_in_leaves_the_actor_or_the_attempted_name_in_its_response() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("exofit.db")).await.unwrap();
    let clinic = ClinicId::default_clinic();
    let id = store
        .create_user(
            &clinic,
            "alice",
            Role::Clinician,
            &password::hash(ALICE_PASSWORD),
        )
        .await
        .unwrap();
    let router = exofit::http::app(store.clone(), &AppConfig::default());
    let attempt = |pw: &str| {
        axum::http::Request::post("/api/v1/auth/sign-in")
            .header("content-type", "application/json")
            .body(Body::from(
                json!({"name": "Alice", "password": pw}).to_string(),
            ))
            .unwrap()
    };
    let failed = router.clone().oneshot(attempt("wrong")).await.unwrap();
    assert_eq!(failed.status(), 401);
    assert_eq!(
        failed.extensions().get::<SignInName>(),
        Some(&SignInName(Some("Alice".into())))
    );
    assert!(failed.extensions().get::<Actor>().is_none());
    let signed_in = router.oneshot(attempt(ALICE_PASSWORD)).await.unwrap();
    assert_eq!(signed_in.status(), 200);
    assert_eq!(
        signed_in.extensions().get::<Actor>(),
        Some(&Actor {
            principal: Principal::User {
                id,
                name: "alice".into()
            },
            clinic,
            role: Role::Clinician,
        })
    );
}

#[tokio::test]
async fn the_demo_adds_its_data_with_a_token_it_revokes_and_a_clinician_who_can_sign_in() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("exofit.db")).await.unwrap();
    assert!(exofit::demo::fill_if_empty(&store).await.unwrap());
    let tokens = store.tokens(None).await.unwrap();
    assert_eq!(tokens.len(), 1);
    assert!(tokens[0].revoked_at.is_some(), "{tokens:?}");
    // A second start adds nothing, and revokes its token too.
    assert!(!exofit::demo::fill_if_empty(&store).await.unwrap());
    assert!(
        store
            .tokens(None)
            .await
            .unwrap()
            .iter()
            .all(|t| t.revoked_at.is_some())
    );

    let password = exofit::demo::demo_clinician(&store).await.unwrap().unwrap();
    assert_eq!(exofit::demo::demo_clinician(&store).await.unwrap(), None);
    // A clinician is no admin: the newcomer still gets a setup link.
    assert!(
        exofit::serve::setup_link_if_no_admin(&store)
            .await
            .unwrap()
            .is_some()
    );
    store.close().await;
    let app = spawn_app_in(dir, AppConfig::default()).await;
    let session = app.sign_in("demo", &password).await;
    let me: Value = app.me(&session).await.json().await.unwrap();
    assert_eq!(me["role"], "clinician");
}

/// `exofit serve --demo` itself: on standard output, the demo clinician's password and the
/// first admin's setup link, both of which work.
#[tokio::test]
async fn serve_prints_a_working_setup_link_and_the_demo_password() {
    use std::io::{BufRead, BufReader};
    use std::process::Command;

    let dir = tempfile::tempdir().unwrap();
    let args = ["--demo", "--bind", "127.0.0.1:0"];
    let mut child = crate::support::serve_process(dir.path(), &args, "warn");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut demo_password = None;
    let link = loop {
        let line = lines.next().expect("serve prints the setup link").unwrap();
        if let Some(rest) = line.split("with the password ").nth(1) {
            demo_password = Some(rest.trim().to_string());
        }
        if let Some(rest) = line.split(" at http://").nth(1) {
            break rest.split(' ').next().unwrap().to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    let (address, token) = link.split_once("/setup.html#token=").unwrap();
    let base = format!("http://{address}");
    let response = client_with(None)
        .post(format!("{base}/api/v1/auth/setup"))
        .json(&json!({"setup_token": token, "name": "first-admin",
                      "password": "the admin's long passphrase"}))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let response = client_with(None)
        .post(format!("{base}/api/v1/auth/sign-in"))
        .json(&json!({"name": "demo", "password": demo_password.expect("the demo password")}))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let body: Value = response.json().await.unwrap();
    assert_eq!(body["role"], "clinician");
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(child.wait().unwrap().success());
}
