//! A small Chrome DevTools Protocol client: the tests' look at a page in a real browser (what it
//! logs as errors, what its scripts compute, what it looks like).
//!
//! Chromium runs headless with `--remote-debugging-pipe`: commands go to its fd 3 and replies and
//! events come from its fd 4, each JSON message ended by a NUL byte. A pipe needs no free port and
//! no polling of a port file, and it closes when Chromium exits, so a dead browser is an error, not
//! a hang. Every wait has a timeout and names what it was waiting for.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{json, Value};

/// How long any one wait lasts before it is an error (a cold start of Chromium on a loaded CI
/// machine takes seconds; a minute means it is stuck).
pub const TIMEOUT: Duration = Duration::from_secs(60);

/// Flags for a headless Chromium on a closed network as root (CI): no sandbox (root cannot have
/// it), no GPU, nothing that phones home or waits for it, /tmp instead of a small /dev/shm.
const FLAGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
];

/// The Chromium to test with: Debian's `/usr/bin/chromium` (what `.ci/install-chromium.sh`
/// installs), else `chromium` or `chromium-browser` on PATH; None when there is none.
pub fn chromium() -> Option<PathBuf> {
    let debian = Path::new("/usr/bin/chromium");
    if debian.is_file() {
        return Some(debian.to_path_buf());
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser"].iter().find_map(|name| std::env::split_paths(&path).map(|d| d.join(name)).find(|p| p.is_file()))
}

/// A running headless Chromium and at most one open page.
pub struct Browser {
    child: Child,
    commands: ChildStdin,
    messages: Receiver<Result<Value, String>>,
    next_id: u64,
    /// The open page: its target and the session its commands carry.
    target: Option<String>,
    session: Option<String>,
    /// `Page.loadEventFired` events of the open page's session so far.
    loads: u64,
    errors: Vec<String>,
    /// How long each wait lasts (TIMEOUT unless a test changes it).
    pub timeout: Duration,
    stderr_path: PathBuf,
    /// Chromium's profile, with its stderr file; removed when the browser is dropped.
    _profile: tempfile::TempDir,
}

impl Browser {
    /// Starts `exe` (a Chromium) headless on a fresh profile, and checks it answers.
    pub fn launch(exe: &Path) -> Result<Browser, String> {
        let dir = tempfile::Builder::new().prefix("repro-chromium-").tempdir().map_err(|e| format!("temp dir for Chromium: {e}"))?;
        let stderr_path = dir.path().join("chromium.stderr");
        let stderr = File::create(&stderr_path).map_err(|e| format!("{}: {e}", stderr_path.display()))?;
        // Safe Rust cannot hand a child fds 3 and 4; sh can: our stdin pipe becomes its fd 3 and our
        // stdout pipe its fd 4, then `exec` replaces sh by Chromium (same pid, so kill reaches it).
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(r#"exec "$0" "$@" 3<&0 4>&1 0</dev/null 1>/dev/null"#)
            .arg(exe)
            .args(FLAGS)
            .arg("--remote-debugging-pipe")
            .arg(format!("--user-data-dir={}", dir.path().display()))
            .arg("about:blank")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .spawn()
            .map_err(|e| format!("starting {}: {e}", exe.display()))?;
        let commands = child.stdin.take().expect("piped stdin");
        let replies = child.stdout.take().expect("piped stdout");
        let (tx, messages) = mpsc::channel();
        // The reader owns the pipe; it ends when Chromium closes it (exit) or we stop listening.
        std::thread::Builder::new()
            .name("cdp-reader".into())
            .spawn(move || {
                let mut r = BufReader::new(replies);
                let mut buf = Vec::new();
                loop {
                    buf.clear();
                    match r.read_until(0, &mut buf) {
                        Ok(0) => return,
                        Ok(_) => {
                            if buf.last() == Some(&0) {
                                buf.pop();
                            }
                            let msg =
                                serde_json::from_slice(&buf).map_err(|e| format!("unreadable CDP message ({e}): {}", String::from_utf8_lossy(&buf)));
                            if tx.send(msg).is_err() {
                                return;
                            }
                        }
                        Err(e) => {
                            let _ = tx.send(Err(format!("reading Chromium's pipe: {e}")));
                            return;
                        }
                    }
                }
            })
            .map_err(|e| format!("CDP reader thread: {e}"))?;
        let mut b = Browser {
            child,
            commands,
            messages,
            next_id: 0,
            target: None,
            session: None,
            loads: 0,
            errors: Vec::new(),
            timeout: TIMEOUT,
            stderr_path,
            _profile: dir,
        };
        b.call("Browser.getVersion", json!({}), false)?;
        Ok(b)
    }

    /// Opens `url` in a new page of `width` x `height` CSS pixels (closing the page before) and
    /// waits for its load event. Errors the page reports are collected from here on.
    pub fn open(&mut self, url: &str, width: u32, height: u32) -> Result<(), String> {
        if let Some(t) = self.target.take() {
            self.session = None;
            self.call("Target.closeTarget", json!({ "targetId": t }), false)?;
        }
        self.errors.clear();
        let t = self.call("Target.createTarget", json!({ "url": "about:blank" }), false)?;
        let target = t["targetId"].as_str().ok_or_else(|| format!("Target.createTarget gave no targetId: {t}"))?.to_string();
        self.target = Some(target.clone());
        let a = self.call("Target.attachToTarget", json!({ "targetId": target, "flatten": true }), false)?;
        let session = a["sessionId"].as_str().ok_or_else(|| format!("Target.attachToTarget gave no sessionId: {a}"))?.to_string();
        self.session = Some(session);
        for domain in ["Runtime", "Log", "Page"] {
            self.call(&format!("{domain}.enable"), json!({}), true)?;
        }
        let metrics = json!({ "width": width, "height": height, "deviceScaleFactor": 1, "mobile": false });
        self.call("Emulation.setDeviceMetricsOverride", metrics, true)?;
        // A load event before the navigation is about:blank's; count only those after.
        self.loads = 0;
        let nav = self.call("Page.navigate", json!({ "url": url }), true)?;
        if let Some(e) = nav.get("errorText").and_then(Value::as_str) {
            return Err(format!("Page.navigate {url}: {e}"));
        }
        // about:blank's load event may still arrive after the navigation started (it comes from
        // another process); a load event counts once the document is complete and is not blank.
        let deadline = Instant::now() + self.timeout;
        loop {
            let seen = self.loads;
            self.wait_for(&format!("Page.loadEventFired of {url}"), deadline, |b| b.loads > seen)?;
            // An error here is a document being replaced: the next load event is the one.
            if let Ok(state) = self.eval("[document.readyState, location.href]") {
                if state[0] == "complete" && (state[1] != "about:blank" || url == "about:blank") {
                    return Ok(());
                }
            }
        }
    }

    /// The value of a JavaScript expression in the open page (a promise is awaited); a thrown
    /// exception is an error with its message.
    pub fn eval(&mut self, expression: &str) -> Result<Value, String> {
        let r = self.call("Runtime.evaluate", json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }), true)?;
        if let Some(d) = r.get("exceptionDetails") {
            return Err(format!("{expression}: {}", exception_text(d)));
        }
        Ok(r["result"].get("value").cloned().unwrap_or(Value::Null))
    }

    /// Everything the open page reported as an error since `open`: console.error and failed
    /// console.assert calls, uncaught exceptions, and error entries of the log (a resource that
    /// failed to load, a refused script). Events are read while waiting for a reply, so what
    /// the page reports after `open` (a timer's exception) shows after the next `eval`.
    pub fn errors(&self) -> Vec<String> {
        self.errors.clone()
    }

    /// A PNG of the whole page (not just the viewport) at one device pixel per CSS pixel.
    pub fn screenshot(&mut self, path: &Path) -> Result<(), String> {
        let m = self.call("Page.getLayoutMetrics", json!({}), true)?;
        let size = &m["cssContentSize"];
        let (Some(w), Some(h)) = (size["width"].as_f64(), size["height"].as_f64()) else {
            return Err(format!("Page.getLayoutMetrics gave no cssContentSize: {m}"));
        };
        let clip = json!({ "x": 0, "y": 0, "width": w.ceil(), "height": h.ceil(), "scale": 1 });
        let shot = self.call("Page.captureScreenshot", json!({ "format": "png", "captureBeyondViewport": true, "clip": clip }), true)?;
        let data = shot["data"].as_str().ok_or_else(|| "Page.captureScreenshot gave no data".to_string())?;
        let png = base64::engine::general_purpose::STANDARD.decode(data).map_err(|e| format!("screenshot base64: {e}"))?;
        std::fs::write(path, png).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Sends a command (to the open page when `page`, else to the browser) and returns its
    /// result, keeping the events that arrive meanwhile.
    fn call(&mut self, method: &str, params: Value, page: bool) -> Result<Value, String> {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if page {
            let s = self.session.clone().ok_or_else(|| format!("{method}: no page is open"))?;
            msg["sessionId"] = Value::String(s);
        }
        let mut bytes = serde_json::to_vec(&msg).expect("JSON");
        bytes.push(0);
        if let Err(e) = self.commands.write_all(&bytes).and_then(|_| self.commands.flush()) {
            return Err(format!("sending {method}: {e}{}", self.exit_report()));
        }
        let mut reply = None;
        self.wait_for_message(&format!("the reply to {method}"), |m| {
            if m.get("id").and_then(Value::as_u64) == Some(id) {
                reply = Some(m.clone());
                true
            } else {
                false
            }
        })?;
        let reply = reply.expect("matched reply");
        match reply.get("error") {
            Some(e) => Err(format!("{method}: {}", e.get("message").and_then(Value::as_str).map_or_else(|| e.to_string(), String::from))),
            None => Ok(reply.get("result").cloned().unwrap_or(Value::Null)),
        }
    }

    /// Waits until `done` holds of the browser's state, which the events read meanwhile update.
    fn wait_for(&mut self, what: &str, deadline: Instant, done: impl Fn(&Browser) -> bool) -> Result<(), String> {
        while !done(self) {
            self.wait_for_message_until(what, deadline, |_| true)?;
        }
        Ok(())
    }

    /// Reads messages until one satisfies `is_it`, for at most `self.timeout`.
    fn wait_for_message(&mut self, what: &str, is_it: impl FnMut(&Value) -> bool) -> Result<(), String> {
        let deadline = Instant::now() + self.timeout;
        self.wait_for_message_until(what, deadline, is_it)
    }

    /// Reads messages until one satisfies `is_it` (every event read is recorded first); an error
    /// at `deadline`, or when Chromium has gone.
    fn wait_for_message_until(&mut self, what: &str, deadline: Instant, mut is_it: impl FnMut(&Value) -> bool) -> Result<(), String> {
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                let t = self.timeout;
                return Err(format!("timed out after {t:?} waiting for {what}{}", self.exit_report()));
            }
            // In slices, so that an exit that leaves the pipe open (a child holding it) is seen.
            match self.messages.recv_timeout(left.min(Duration::from_millis(500))) {
                Ok(Ok(m)) => {
                    if m.get("method").is_some() {
                        self.record(&m);
                    }
                    if is_it(&m) {
                        return Ok(());
                    }
                }
                Ok(Err(e)) => return Err(format!("waiting for {what}: {e}{}", self.exit_report())),
                Err(RecvTimeoutError::Timeout) => {
                    if let Ok(Some(_)) = self.child.try_wait() {
                        return Err(format!("waiting for {what}{}", self.exit_report()));
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(format!("waiting for {what}: Chromium closed its pipe{}", self.exit_report()));
                }
            }
        }
    }

    /// Keeps what an event of the open page says: its errors and its load events.
    fn record(&mut self, event: &Value) {
        if self.session.is_none() || event.get("sessionId").and_then(Value::as_str) != self.session.as_deref() {
            return;
        }
        let p = &event["params"];
        match event["method"].as_str().unwrap_or("") {
            "Page.loadEventFired" => self.loads += 1,
            "Runtime.consoleAPICalled" => {
                let kind = p["type"].as_str().unwrap_or("");
                if kind == "error" || kind == "assert" {
                    let args: Vec<String> = p["args"].as_array().into_iter().flatten().map(remote_object_text).collect();
                    self.errors.push(format!("console.{kind}: {}", args.join(" ")));
                }
            }
            "Runtime.exceptionThrown" => self.errors.push(format!("exception: {}", exception_text(&p["exceptionDetails"]))),
            "Log.entryAdded" => {
                let e = &p["entry"];
                if e["level"] == "error" {
                    let source = e["source"].as_str().unwrap_or("?");
                    let url = e["url"].as_str().map(|u| format!(" ({u})")).unwrap_or_default();
                    self.errors.push(format!("log {source}: {}{url}", e["text"].as_str().unwrap_or("")));
                }
            }
            _ => {}
        }
    }

    /// Whether Chromium has exited, and the end of its stderr: what a failure message needs.
    fn exit_report(&mut self) -> String {
        let status = match self.child.try_wait() {
            Ok(Some(s)) => format!("; Chromium exited ({s})"),
            _ => String::new(),
        };
        let err = std::fs::read(&self.stderr_path).unwrap_or_default();
        let err = String::from_utf8_lossy(&err);
        // Without a D-Bus, Chromium logs its failed calls to it by the dozen; they are never the cause.
        let lines: Vec<&str> = err.lines().filter(|l| !l.contains(":ERROR:dbus/")).collect();
        let tail = lines[lines.len().saturating_sub(20)..].join("\n");
        if tail.trim().is_empty() {
            status
        } else {
            format!("{status}; end of Chromium's stderr ({}):\n{tail}", self.stderr_path.display())
        }
    }
}

impl Drop for Browser {
    /// Asks Chromium to close, gives it 5 s, then kills it; the profile directory goes after.
    fn drop(&mut self) {
        let _ = self.commands.write_all(b"{\"id\":0,\"method\":\"Browser.close\"}\0").and_then(|_| self.commands.flush());
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A console argument as text: its value (strings unquoted), else its description.
fn remote_object_text(o: &Value) -> String {
    match o.get("value") {
        Some(Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
        None => o
            .get("description")
            .or(o.get("unserializableValue"))
            .and_then(Value::as_str)
            .unwrap_or_else(|| o["type"].as_str().unwrap_or("?"))
            .to_string(),
    }
}

/// An exception's text ("Uncaught") and the exception's own description (message and stack).
fn exception_text(d: &Value) -> String {
    let text = d["text"].as_str().unwrap_or("exception");
    match d["exception"]["description"].as_str() {
        Some(desc) => format!("{text} {desc}"),
        None => text.to_string(),
    }
}
