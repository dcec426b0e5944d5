//! The page's files (`--web`), served at `/` by tower-http's `ServeDir`, behind two checks
//! it does not make (issue 19, items 6 and 11):
//! - a path that starts with `//` is 404: `ServeDir` would answer `GET //js` with
//!   `307 Location: //js/`, which a browser reads as another host (an open redirect);
//! - a file whose real path (every symlink resolved) lies outside the folder is 404, so a
//!   link placed in `web/` cannot publish the rest of the disk.
//!
//! Everything else (`..` refused, `index.html` for a folder, content types, ranges) is
//! `ServeDir`'s.

use std::convert::Infallible;
use std::path::{Path, PathBuf};

use axum::extract::Request;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use tower::ServiceExt;
use tower_http::services::ServeDir;

/// The service for the router's fallback: the folder's files, checked as above.
pub fn files(
    dir: PathBuf,
) -> impl tower::Service<
    Request,
    Response = Response,
    Error = Infallible,
    Future = impl Future<Output = Result<Response, Infallible>> + Send,
> + Clone
+ Send
+ 'static {
    let serve_dir = ServeDir::new(&dir);
    tower::service_fn(move |request: Request| {
        let (serve_dir, dir) = (serve_dir.clone(), dir.clone());
        async move {
            if !may_serve(&dir, request.uri().path()) {
                return Ok(StatusCode::NOT_FOUND.into_response());
            }
            let answer = serve_dir.oneshot(request).await;
            Ok(match answer {
                Ok(answer) => answer.map(axum::body::Body::new),
                Err(never) => match never {},
            })
        }
    })
}

/// Whether `path` may be handed to `ServeDir`: not `//...`, and not a file that resolves
/// outside `dir`. A path that names nothing is handed on (it is `ServeDir`'s 404).
fn may_serve(dir: &Path, path: &str) -> bool {
    if path.starts_with("//") {
        return false;
    }
    let Ok(decoded) = percent_encoding::percent_decode_str(path).decode_utf8() else {
        // Not UTF-8: ServeDir refuses it as well.
        return true;
    };
    let Ok(root) = dir.canonicalize() else {
        return true;
    };
    let mut file = dir.join(decoded.trim_start_matches('/'));
    if file.is_dir() {
        file.push("index.html");
    }
    match file.canonicalize() {
        Ok(real) => real.starts_with(&root),
        Err(_) => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_slashes_and_links_out_of_the_folder_are_refused() {
        let outside = tempfile::tempdir().unwrap();
        std::fs::write(outside.path().join("secret.txt"), "not for the web").unwrap();
        let web = tempfile::tempdir().unwrap();
        std::fs::write(web.path().join("index.html"), "<!doctype html>").unwrap();
        std::fs::create_dir(web.path().join("js")).unwrap();
        std::os::unix::fs::symlink(
            outside.path().join("secret.txt"),
            web.path().join("leak.txt"),
        )
        .unwrap();
        std::os::unix::fs::symlink(outside.path(), web.path().join("elsewhere")).unwrap();
        let dir = web.path();
        assert!(may_serve(dir, "/index.html"));
        assert!(may_serve(dir, "/"));
        assert!(may_serve(dir, "/js"));
        assert!(may_serve(dir, "/no-such-file"));
        assert!(!may_serve(dir, "//js"));
        assert!(!may_serve(dir, "//evil.example/x"));
        assert!(!may_serve(dir, "/leak.txt"));
        assert!(!may_serve(dir, "/elsewhere/secret.txt"));
        assert!(!may_serve(dir, "/%6Ceak.txt"));
    }
}
