// The first admin's setup page (setup.html): reads the one-time token from the link's
// fragment (never sent to the server in a URL, so it is in no log), posts the chosen name and
// password to /api/v1/auth/setup, and says what the service answered.
"use strict";

(function () {
  const token = new URLSearchParams(window.location.hash.slice(1)).get("token");
  // The token stays in memory only: out of the address bar and the history.
  history.replaceState(null, "", window.location.pathname);
  const form = document.getElementById("setup");
  const message = document.getElementById("message");
  if (!token) {
    document.getElementById("no-token").hidden = false;
    return;
  }
  form.hidden = false;

  // The problem+json answer as one sentence per bad field.
  function describe(problem) {
    if (Array.isArray(problem.errors) && problem.errors.length > 0) {
      return problem.errors.map((e) => e.field + ": " + e.message).join("; ");
    }
    return problem.detail || problem.title || "the service refused";
  }

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const name = document.getElementById("name").value.trim();
    const password = document.getElementById("password").value;
    if (password !== document.getElementById("again").value) {
      message.textContent = "The two passwords differ.";
      return;
    }
    message.textContent = "Creating the admin...";
    let response;
    try {
      response = await fetch("/api/v1/auth/setup", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        credentials: "same-origin",
        body: JSON.stringify({ setup_token: token, name: name, password: password }),
      });
    } catch (e) {
      message.textContent = "The service cannot be reached: " + e.message;
      return;
    }
    const body = await response.json().catch(() => ({}));
    if (response.ok) {
      form.hidden = true;
      message.textContent = "";
      document.getElementById("done").hidden = false;
    } else {
      message.textContent = "Not done: " + describe(body);
    }
  });
})();
