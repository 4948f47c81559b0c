//! A loopback test server that speaks the Ollama and OpenAI chat protocols and misbehaves on
//! command. Each request takes the next scripted action; when the script is empty it answers
//! like a model that lists the allowed ids in order.

#![allow(dead_code)]

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::Duration;

/// Which protocol the server speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Proto {
    Ollama,
    OpenAi,
}

/// What the server does with one request.
#[derive(Debug, Clone)]
pub(crate) enum Action {
    /// Answer as the model would, with this text and finish (`stop`, `length`).
    Model { text: String, finish: &'static str },
    /// Refuse (OpenAI `refusal`).
    Refuse(String),
    /// Reply with a raw status and body.
    Raw { status: u16, body: String, retry_after: Option<u64> },
    /// Never answer (hold the connection for this long).
    Hang(Duration),
    /// Close the connection without answering.
    Close,
}

/// A request the server saw.
#[derive(Debug, Clone)]
pub(crate) struct Seen {
    pub path: String,
    pub headers: String,
    pub body: serde_json::Value,
}

pub(crate) struct TestServer {
    pub base: String,
    pub proto: Proto,
    script: Arc<Mutex<VecDeque<Action>>>,
    seen: Arc<Mutex<Vec<Seen>>>,
}

fn allowed_ids(proto: Proto, body: &serde_json::Value) -> Vec<String> {
    let schema = match proto {
        Proto::Ollama => &body["format"],
        Proto::OpenAi if body["response_format"]["type"] == "json_object" => {
            &body["response_format"]["schema"]
        }
        Proto::OpenAi => &body["response_format"]["json_schema"]["schema"],
    };
    schema["properties"]["order"]["items"]["enum"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_owned)).collect())
        .unwrap_or_default()
}

pub(crate) fn model_body(proto: Proto, text: &str, finish: &str) -> String {
    match proto {
        Proto::Ollama => serde_json::json!({
            "model": "m", "message": {"role": "assistant", "content": text}, "done": true,
            "done_reason": finish, "prompt_eval_count": 20, "eval_count": 5
        })
        .to_string(),
        Proto::OpenAi => serde_json::json!({
            "id": "x", "object": "chat.completion",
            "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": finish}],
            "usage": {"total_tokens": 25}
        })
        .to_string(),
    }
}

fn respond(stream: &mut TcpStream, status: u16, body: &str, retry_after: Option<u64>) {
    let reason = match status {
        200 => "OK",
        404 => "Not Found",
        429 => "Too Many Requests",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "Status",
    };
    let extra = retry_after.map(|s| format!("Retry-After: {s}\r\n")).unwrap_or_default();
    let msg = format!(
        "HTTP/1.1 {status} {reason}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n{extra}Connection: close\r\n\r\n{body}",
        body.len()
    );
    let _ = stream.write_all(msg.as_bytes());
    let _ = stream.flush();
}

fn read_request(stream: &mut TcpStream) -> Option<(String, String, Vec<u8>)> {
    let mut buf = Vec::new();
    let mut chunk = [0u8; 4096];
    let header_end;
    loop {
        let n = stream.read(&mut chunk).ok()?;
        if n == 0 {
            return None;
        }
        buf.extend_from_slice(&chunk[..n]);
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            header_end = i + 4;
            break;
        }
        if buf.len() > 1 << 20 {
            return None;
        }
    }
    let head = String::from_utf8_lossy(&buf[..header_end]).into_owned();
    let len = head
        .lines()
        .find_map(|l| {
            l.to_ascii_lowercase()
                .strip_prefix("content-length:")
                .map(|v| v.trim().parse::<usize>().unwrap_or(0))
        })
        .unwrap_or(0);
    let mut body = buf[header_end..].to_vec();
    while body.len() < len {
        let n = stream.read(&mut chunk).ok()?;
        if n == 0 {
            break;
        }
        body.extend_from_slice(&chunk[..n]);
    }
    let path = head.lines().next().unwrap_or("").split_whitespace().nth(1).unwrap_or("").to_owned();
    Some((path, head, body))
}

impl TestServer {
    pub(crate) fn start(proto: Proto, script: Vec<Action>) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
        let addr = listener.local_addr().unwrap();
        let script = Arc::new(Mutex::new(VecDeque::from(script)));
        let seen = Arc::new(Mutex::new(Vec::new()));
        let (s2, seen2) = (script.clone(), seen.clone());
        thread::spawn(move || {
            for stream in listener.incoming() {
                let Ok(mut stream) = stream else { continue };
                let (s3, seen3) = (s2.clone(), seen2.clone());
                thread::spawn(move || {
                    let Some((path, headers, body)) = read_request(&mut stream) else { return };
                    let body: serde_json::Value =
                        serde_json::from_slice(&body).unwrap_or(serde_json::Value::Null);
                    seen3.lock().unwrap().push(Seen { path, headers, body: body.clone() });
                    let action = s3.lock().unwrap().pop_front();
                    match action {
                        None => {
                            let ids = allowed_ids(proto, &body);
                            let text = serde_json::json!({"order": ids}).to_string();
                            respond(&mut stream, 200, &model_body(proto, &text, "stop"), None);
                        }
                        Some(Action::Model { text, finish }) => {
                            respond(&mut stream, 200, &model_body(proto, &text, finish), None)
                        }
                        Some(Action::Refuse(r)) => {
                            let body = serde_json::json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": null, "refusal": r}, "finish_reason": "stop"}]});
                            respond(&mut stream, 200, &body.to_string(), None);
                        }
                        Some(Action::Raw { status, body, retry_after }) => {
                            respond(&mut stream, status, &body, retry_after)
                        }
                        Some(Action::Hang(d)) => thread::sleep(d),
                        Some(Action::Close) => {}
                    }
                });
            }
        });
        let base = match proto {
            Proto::Ollama => format!("http://{addr}"),
            Proto::OpenAi => format!("http://{addr}/v1"),
        };
        Self { base, proto, script, seen }
    }

    pub(crate) fn push(&self, action: Action) {
        self.script.lock().unwrap().push_back(action);
    }

    pub(crate) fn requests(&self) -> Vec<Seen> {
        self.seen.lock().unwrap().clone()
    }
}
