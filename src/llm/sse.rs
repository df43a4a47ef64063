//! Incremental Server-Sent Events decoder for streamed LLM replies.
//!
//! Bytes arrive in arbitrary chunks: a chunk may end in the middle of a line, of an event, or of a
//! multi-byte UTF-8 character. Lines are split on bytes (`\n`, `\r\n`, `\r`), which never occur inside
//! a UTF-8 sequence, and only complete lines are decoded. An over-long line is an error, not unbounded memory.
//! The decoder also tells data from keep-alives ([`SseDecoder::take_data_seen`]): comment lines and
//! blank lines are not data, so a server that only sends keep-alives stays idle.

/// One dispatched event: its `event:` name (if any) and its `data:` lines joined by `\n`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SseEvent {
    pub event: Option<String>,
    pub data: String,
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SseError {
    #[error("stream line longer than {0} bytes")]
    LineTooLong(usize),
}

/// Feed it byte chunks; it returns the events completed so far.
#[derive(Debug)]
pub struct SseDecoder {
    buf: Vec<u8>,
    event: Option<String>,
    data: Vec<String>,
    max_line: usize,
    /// A `\r` ended the previous chunk: a `\n` starting the next one belongs to it.
    pending_cr: bool,
    /// Bytes of a field line (not a comment, not blank) arrived since the last `take_data_seen`.
    data_seen: bool,
}

impl Default for SseDecoder {
    fn default() -> Self {
        SseDecoder::new(16 * 1024 * 1024)
    }
}

impl SseDecoder {
    pub fn new(max_line: usize) -> Self {
        SseDecoder {
            buf: Vec::new(),
            event: None,
            data: Vec::new(),
            max_line,
            pending_cr: false,
            data_seen: false,
        }
    }

    /// Whether anything but keep-alives (comment lines, blank lines) arrived since the last call.
    pub fn take_data_seen(&mut self) -> bool {
        std::mem::take(&mut self.data_seen)
    }

    pub fn feed(&mut self, chunk: &[u8]) -> Result<Vec<SseEvent>, SseError> {
        let mut out = Vec::new();
        let mut bytes = chunk;
        if self.pending_cr {
            self.pending_cr = false;
            if bytes.first() == Some(&b'\n') {
                bytes = &bytes[1..];
            }
        }
        let mut start = 0;
        let mut i = 0;
        while i < bytes.len() {
            let b = bytes[i];
            if b == b'\n' || b == b'\r' {
                self.buf.extend_from_slice(&bytes[start..i]);
                let line = std::mem::take(&mut self.buf);
                self.line(&line, &mut out);
                if b == b'\r' {
                    if i + 1 == bytes.len() {
                        self.pending_cr = true;
                    } else if bytes[i + 1] == b'\n' {
                        i += 1;
                    }
                }
                start = i + 1;
            }
            i += 1;
        }
        self.buf.extend_from_slice(&bytes[start..]);
        // A field line still arriving counts as data (a comment is known by its first byte).
        if start < bytes.len() && self.buf.first() != Some(&b':') {
            self.data_seen = true;
        }
        if self.buf.len() > self.max_line {
            self.buf.clear();
            return Err(SseError::LineTooLong(self.max_line));
        }
        Ok(out)
    }

    /// Ends the stream: an event not yet closed by a blank line is dispatched (servers often omit it).
    pub fn finish(&mut self) -> Option<SseEvent> {
        if !self.buf.is_empty() {
            let line = std::mem::take(&mut self.buf);
            let mut out = Vec::new();
            self.line(&line, &mut out);
            if let Some(e) = out.pop() {
                return Some(e);
            }
        }
        self.dispatch()
    }

    fn dispatch(&mut self) -> Option<SseEvent> {
        if self.data.is_empty() {
            self.event = None;
            return None;
        }
        let data = std::mem::take(&mut self.data).join("\n");
        Some(SseEvent {
            event: self.event.take(),
            data,
        })
    }

    fn line(&mut self, raw: &[u8], out: &mut Vec<SseEvent>) {
        if raw.is_empty() {
            if let Some(e) = self.dispatch() {
                out.push(e);
            }
            return;
        }
        let line = String::from_utf8_lossy(raw);
        if line.starts_with(':') {
            return; // comment / keep-alive
        }
        self.data_seen = true;
        let (field, value) = match line.find(':') {
            Some(i) => {
                let v = &line[i + 1..];
                (&line[..i], v.strip_prefix(' ').unwrap_or(v))
            }
            None => (&line[..], ""),
        };
        match field {
            "data" => self.data.push(value.to_string()),
            "event" => self.event = Some(value.to_string()),
            _ => {} // id, retry and unknown fields are not used by LLM APIs
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(chunks: &[&[u8]]) -> Vec<SseEvent> {
        let mut d = SseDecoder::default();
        let mut out = Vec::new();
        for c in chunks {
            out.extend(d.feed(c).unwrap());
        }
        out.extend(d.finish());
        out
    }

    #[test]
    fn decodes_events_split_anywhere() {
        let stream = "event: message\ndata: {\"t\": \"h\u{e9}llo \u{1F600}\"}\n\n: ping\r\ndata: a\r\ndata: b\r\n\r\ndata: [DONE]\n\n";
        let whole = all(&[stream.as_bytes()]);
        assert_eq!(whole.len(), 3);
        assert_eq!(whole[0].event.as_deref(), Some("message"));
        assert_eq!(whole[1].data, "a\nb");
        assert_eq!(whole[2].data, "[DONE]");
        let bytes = stream.as_bytes();
        for split in 1..bytes.len() {
            let (a, b) = bytes.split_at(split);
            assert_eq!(all(&[a, b]), whole, "split at {split}");
        }
        let singles: Vec<&[u8]> = bytes.chunks(1).collect();
        assert_eq!(all(&singles), whole);
    }

    #[test]
    fn last_event_without_blank_line_is_kept_and_long_lines_refused() {
        assert_eq!(
            all(&[b"data: x"]),
            vec![SseEvent {
                event: None,
                data: "x".into()
            }]
        );
        let mut d = SseDecoder::new(8);
        assert_eq!(d.feed(b"data: 0123456789"), Err(SseError::LineTooLong(8)));
    }

    #[test]
    fn keep_alives_are_not_data() {
        let mut d = SseDecoder::default();
        assert!(!d.take_data_seen());
        for keep_alive in [
            &b": ping\n\n"[..],
            b":",
            b" still waiting\r\n",
            b"\n",
            b"\r\n",
        ] {
            d.feed(keep_alive).unwrap();
            assert!(!d.take_data_seen(), "{keep_alive:?}");
        }
        // A field line counts as soon as its first bytes arrive, and once complete.
        d.feed(b"da").unwrap();
        assert!(d.take_data_seen());
        d.feed(b"ta: x\n").unwrap();
        assert!(d.take_data_seen());
        assert_eq!(d.feed(b"\n").unwrap().len(), 1);
        assert!(!d.take_data_seen());
        d.feed(b"event: ping\n").unwrap();
        assert!(d.take_data_seen());
    }
}
