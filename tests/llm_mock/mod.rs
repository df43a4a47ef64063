//! A scripted HTTP/1.1 server on loopback for the provider tests: it records each request and answers
//! with the next scripted reply, written byte for byte (chunked framing, pauses, hangs, dropped
//! connections) so tests control exactly how a reply is split.
#![allow(dead_code)]

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};

#[derive(Clone, Debug)]
pub struct Recorded {
    pub method: String,
    pub path: String,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Recorded {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body).expect("request body is JSON")
    }
}

#[derive(Clone, Debug)]
enum Step {
    Write(Vec<u8>),
    Sleep(Duration),
    /// Stop answering but keep the connection open.
    Hang,
    /// Close the connection (mid-body if the framing is not finished).
    Close,
}

#[derive(Clone, Debug)]
pub struct Reply {
    steps: Vec<Step>,
}

impl Reply {
    /// A complete reply with a Content-Length body.
    pub fn full(status: u16, headers: &[(&str, &str)], body: &str) -> Reply {
        let mut head = format!("HTTP/1.1 {status} X\r\nContent-Length: {}\r\n", body.len());
        for (k, v) in headers {
            head.push_str(&format!("{k}: {v}\r\n"));
        }
        head.push_str("\r\n");
        head.push_str(body);
        Reply {
            steps: vec![Step::Write(head.into_bytes())],
        }
    }

    pub fn json(status: u16, body: &serde_json::Value) -> Reply {
        Reply::full(
            status,
            &[("Content-Type", "application/json")],
            &body.to_string(),
        )
    }

    /// A 200 event stream sent in exactly these byte pieces (one chunked frame each, with a pause
    /// between them so they arrive as separate reads), then the terminating frame.
    pub fn sse(pieces: Vec<Vec<u8>>) -> Reply {
        Reply::sse_open(pieces).finish()
    }

    /// Like [`Reply::sse`] but without the terminating frame: add `finish`, `drop_connection` or `hang`.
    pub fn sse_open(pieces: Vec<Vec<u8>>) -> Reply {
        let mut steps = vec![Step::Write(
            b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nTransfer-Encoding: chunked\r\n\r\n"
                .to_vec(),
        )];
        for p in pieces {
            let mut frame = format!("{:x}\r\n", p.len()).into_bytes();
            frame.extend_from_slice(&p);
            frame.extend_from_slice(b"\r\n");
            steps.push(Step::Write(frame));
            steps.push(Step::Sleep(Duration::from_millis(15)));
        }
        Reply { steps }
    }

    pub fn finish(mut self) -> Reply {
        self.steps.push(Step::Write(b"0\r\n\r\n".to_vec()));
        self
    }

    pub fn drop_connection(mut self) -> Reply {
        self.steps.push(Step::Close);
        self
    }

    pub fn hang(mut self) -> Reply {
        self.steps.push(Step::Hang);
        self
    }

    /// A streamed OpenAI chat-completions reply carrying `text` in content deltas of 40 bytes, then
    /// the stop frame and usage (100 prompt, 50 completion tokens), delivered in uneven 97-byte
    /// pieces that split events and UTF-8 sequences.
    pub fn openai_stream(text: &str) -> Reply {
        Reply::openai_stream_usage(text, true)
    }

    /// [`Reply::openai_stream`] with or without its usage frame (a server that ignores
    /// `stream_options.include_usage` sends none).
    pub fn openai_stream_usage(text: &str, usage: bool) -> Reply {
        let mut events = String::new();
        let mut rest = text;
        while !rest.is_empty() {
            let mut cut = rest.len().min(40);
            while !rest.is_char_boundary(cut) {
                cut += 1;
            }
            let v = serde_json::json!({"id": "c1", "object": "chat.completion.chunk", "model": "gpt-mock",
                "choices": [{"index": 0, "delta": {"content": &rest[..cut]}, "finish_reason": null}]});
            events.push_str(&format!("data: {v}\n\n"));
            rest = &rest[cut..];
        }
        events.push_str("data: {\"id\":\"c1\",\"model\":\"gpt-mock\",\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"stop\"}]}\n\n");
        if usage {
            events.push_str("data: {\"id\":\"c1\",\"model\":\"gpt-mock\",\"choices\":[],\"usage\":{\"prompt_tokens\":100,\"completion_tokens\":50,\"total_tokens\":150}}\n\n");
        }
        events.push_str("data: [DONE]\n\n");
        let bytes = events.into_bytes();
        Reply::sse(bytes.chunks(97).map(<[u8]>::to_vec).collect())
    }

    /// Reads the request and never answers.
    pub fn silent() -> Reply {
        Reply {
            steps: vec![Step::Hang],
        }
    }
}

pub struct MockServer {
    pub base: String,
    requests: Arc<Mutex<Vec<Recorded>>>,
}

impl MockServer {
    pub async fn start(replies: Vec<Reply>) -> MockServer {
        let listener = TcpListener::bind("127.0.0.1:0").await.expect("bind");
        let addr = listener.local_addr().expect("addr");
        let requests = Arc::new(Mutex::new(Vec::new()));
        let queue = Arc::new(Mutex::new(VecDeque::from(replies)));
        let recorded = requests.clone();
        tokio::spawn(async move {
            while let Ok((sock, _)) = listener.accept().await {
                tokio::spawn(serve(sock, recorded.clone(), queue.clone()));
            }
        });
        MockServer {
            base: format!("http://{addr}"),
            requests,
        }
    }

    pub fn requests(&self) -> Vec<Recorded> {
        self.requests.lock().expect("lock").clone()
    }
}

async fn serve(
    mut sock: TcpStream,
    recorded: Arc<Mutex<Vec<Recorded>>>,
    queue: Arc<Mutex<VecDeque<Reply>>>,
) {
    let _ = sock.set_nodelay(true);
    let mut buf = Vec::new();
    loop {
        let Some(req) = read_request(&mut sock, &mut buf).await else {
            return;
        };
        recorded.lock().expect("lock").push(req);
        let reply = queue.lock().expect("lock").pop_front().unwrap_or_else(|| {
            Reply::full(
                599,
                &[],
                "{\"error\":{\"message\":\"no more scripted replies\"}}",
            )
        });
        for step in reply.steps {
            match step {
                Step::Write(b) => {
                    if sock.write_all(&b).await.is_err() {
                        return;
                    }
                    let _ = sock.flush().await;
                }
                Step::Sleep(d) => tokio::time::sleep(d).await,
                Step::Hang => {
                    tokio::time::sleep(Duration::from_secs(3600)).await;
                    return;
                }
                Step::Close => {
                    let _ = sock.shutdown().await;
                    return;
                }
            }
        }
    }
}

async fn read_request(sock: &mut TcpStream, buf: &mut Vec<u8>) -> Option<Recorded> {
    let head_end = loop {
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        let mut tmp = [0u8; 4096];
        let n = sock.read(&mut tmp).await.ok()?;
        if n == 0 {
            return None;
        }
        buf.extend_from_slice(&tmp[..n]);
    };
    let head = String::from_utf8_lossy(&buf[..head_end]).to_string();
    let mut lines = head.split("\r\n");
    let mut first = lines.next()?.split(' ');
    let method = first.next()?.to_string();
    let path = first.next()?.to_string();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    let len: usize = headers
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    let body_start = head_end + 4;
    while buf.len() < body_start + len {
        let mut tmp = [0u8; 4096];
        let n = sock.read(&mut tmp).await.ok()?;
        if n == 0 {
            return None;
        }
        buf.extend_from_slice(&tmp[..n]);
    }
    let body = String::from_utf8_lossy(&buf[body_start..body_start + len]).to_string();
    buf.drain(..body_start + len);
    Some(Recorded {
        method,
        path,
        headers,
        body,
    })
}

/// Runs the `pddl-forge` binary with `args`, pointed at an OpenAI-compatible server at `base` with
/// API key `key` (in the environment, as a user would) and `extra` flags; no user config file.
pub fn forge_openai(args: &[&str], base: &str, key: &str, extra: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_pddl-forge"))
        .args(args)
        .args([
            "--provider",
            "openai",
            "--base-url",
            base,
            "--model",
            "gpt-mock",
        ])
        .args(extra)
        .env("OPENAI_API_KEY", key)
        .env("XDG_CONFIG_HOME", "/nonexistent-pddl-forge-test")
        .output()
        .expect("the pddl-forge binary runs")
}
