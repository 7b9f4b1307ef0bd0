//! The header of a `.npy` file: a Python dict literal such as
//! `{'descr': '<f8', 'fortran_order': False, 'shape': (1000, 3), }`, parsed in one pass over
//! its text (each byte looked at once) with a bound on how deeply values nest.
//!
//! A backtracking parser of the same grammar takes time exponential in the nesting depth (a
//! 208-byte header of brackets 24 deep never finished); this one takes time linear in the
//! header's length, and refuses a value nested more than [`MAX_DEPTH`] deep.

use npyz::TypeStr;

/// The deepest nesting of tuples, lists and dicts read in a header (the dict itself is level 1;
/// a plain dtype's header nests 2 deep, its shape being a tuple in the dict).
pub(super) const MAX_DEPTH: usize = 16;

/// What a header says, checked: the element type, the order, the shape (each dimension fits
/// in 64 bits, and so does their product).
pub(super) struct Header {
    /// The dtype: a plain type string, or the text of another (a structured dtype's list).
    pub(super) descr: Descr,
    /// True for Fortran (column-major) order.
    pub(super) fortran: bool,
    /// The dimensions.
    pub(super) shape: Vec<u64>,
}

/// A header's `descr`.
pub(super) enum Descr {
    /// A plain type string such as `<f8`.
    Plain(TypeStr),
    /// Anything else (a structured dtype), described for an error message.
    Other(String),
}

/// Why a header is refused: not a valid header, or a shape too large.
pub(super) enum HeaderError {
    /// Not a `.npy` header dict (the message says where and why).
    Invalid(String),
    /// A shape whose element count does not fit in 64 bits (its text).
    TooLarge(String),
}

/// A Python literal, as far as `.npy` headers use them.
enum Value {
    Str(String),
    /// A non-negative integer; `None` if it does not fit in 64 bits.
    Int(Option<u64>),
    /// A negative integer.
    Negative,
    Bool(bool),
    PyNone,
    /// A tuple or a list.
    Seq(Vec<Value>),
    Dict(Vec<(Value, Value)>),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Str(_) => "a string",
            Value::Int(_) | Value::Negative => "an integer",
            Value::Bool(_) => "a bool",
            Value::PyNone => "None",
            Value::Seq(_) => "a tuple or list",
            Value::Dict(_) => "a dict",
        }
    }
}

/// A parser over the header's bytes, at byte `at`.
struct Parser<'a> {
    text: &'a [u8],
    at: usize,
}

impl Parser<'_> {
    fn error(&self, what: &str) -> String {
        format!("header byte {}: {what}", self.at)
    }

    fn skip_space(&mut self) {
        while self.at < self.text.len() && self.text[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.text.get(self.at).copied()
    }

    /// One value, nested `depth` deep (the dict of the header is at depth 1).
    fn value(&mut self, depth: usize) -> Result<Value, String> {
        self.skip_space();
        let Some(c) = self.peek() else {
            return Err(self.error("the header ends where a value was expected"));
        };
        match c {
            b'(' | b'[' | b'{' => {
                if depth > MAX_DEPTH {
                    return Err(self.error(&format!("values nest more than {MAX_DEPTH} deep")));
                }
                self.at += 1;
                let close = match c {
                    b'(' => b')',
                    b'[' => b']',
                    _ => b'}',
                };
                self.items(c == b'{', close, depth + 1)
            }
            b'\'' | b'"' => self.string(c),
            b'0'..=b'9' | b'-' | b'+' => self.integer(),
            b'A'..=b'Z' | b'a'..=b'z' => {
                let start = self.at;
                while self
                    .peek()
                    .is_some_and(|b| b.is_ascii_alphanumeric() || b == b'_')
                {
                    self.at += 1;
                }
                match &self.text[start..self.at] {
                    b"True" => Ok(Value::Bool(true)),
                    b"False" => Ok(Value::Bool(false)),
                    b"None" => Ok(Value::PyNone),
                    word => {
                        self.at = start;
                        Err(self.error(&format!(
                            "unexpected name {:?}; a header holds strings, integers, \
                             True/False/None, tuples, lists and dicts",
                            String::from_utf8_lossy(word)
                        )))
                    }
                }
            }
            _ => Err(self.error(&format!("unexpected character {:?}", c as char))),
        }
    }

    /// The items of a tuple, list (`dict` false) or dict up to `close`, after its opening
    /// bracket; a trailing comma allowed.
    fn items(&mut self, dict: bool, close: u8, depth: usize) -> Result<Value, String> {
        let mut seq = Vec::new();
        let mut pairs = Vec::new();
        loop {
            self.skip_space();
            if self.peek() == Some(close) {
                self.at += 1;
                return Ok(if dict {
                    Value::Dict(pairs)
                } else {
                    Value::Seq(seq)
                });
            }
            let item = self.value(depth)?;
            if dict {
                self.skip_space();
                if self.peek() != Some(b':') {
                    return Err(self.error("expected ':' after a dict key"));
                }
                self.at += 1;
                let v = self.value(depth)?;
                pairs.push((item, v));
            } else {
                seq.push(item);
            }
            self.skip_space();
            match self.peek() {
                Some(b',') => self.at += 1,
                Some(c) if c == close => {}
                Some(c) => {
                    return Err(self.error(&format!(
                        "expected ',' or '{}', found {:?}",
                        close as char, c as char
                    )))
                }
                None => return Err(self.error(&format!("unclosed '{}'", close as char))),
            }
        }
    }

    /// A quoted string (a backslash escapes the next character).
    fn string(&mut self, quote: u8) -> Result<Value, String> {
        let start = self.at;
        self.at += 1;
        let mut out = Vec::new();
        while let Some(c) = self.peek() {
            self.at += 1;
            match c {
                b'\\' => {
                    let Some(e) = self.peek() else { break };
                    self.at += 1;
                    out.push(match e {
                        b'n' => b'\n',
                        b't' => b'\t',
                        other => other,
                    });
                }
                b'\n' => break,
                c if c == quote => return Ok(Value::Str(String::from_utf8_lossy(&out).into())),
                c => out.push(c),
            }
        }
        self.at = start;
        Err(self.error("unterminated string"))
    }

    /// An integer in decimal, with an optional sign (and Python 2's `L` suffix).
    fn integer(&mut self) -> Result<Value, String> {
        let negative = self.peek() == Some(b'-');
        if matches!(self.peek(), Some(b'-' | b'+')) {
            self.at += 1;
        }
        let mut v: Option<u64> = Some(0);
        let mut digits = 0;
        while let Some(d) = self.peek().filter(u8::is_ascii_digit) {
            v = v
                .and_then(|v| v.checked_mul(10))
                .and_then(|v| v.checked_add(u64::from(d - b'0')));
            digits += 1;
            self.at += 1;
        }
        if matches!(self.peek(), Some(b'L' | b'l')) && digits > 0 {
            self.at += 1;
        }
        if digits == 0 {
            return Err(self.error("a sign without digits"));
        }
        Ok(if negative && v != Some(0) {
            Value::Negative
        } else {
            Value::Int(v)
        })
    }
}

/// Parses and checks a `.npy` header's text.
pub(super) fn parse_header(text: &str) -> Result<Header, HeaderError> {
    let invalid = HeaderError::Invalid;
    let mut p = Parser {
        text: text.as_bytes(),
        at: 0,
    };
    let value = p.value(1).map_err(invalid)?;
    p.skip_space();
    if p.at < p.text.len() {
        return Err(invalid(p.error("text after the header's dict")));
    }
    let Value::Dict(pairs) = value else {
        return Err(invalid(format!(
            "the header is {}, not a dict with keys 'descr', 'fortran_order' and 'shape'",
            value.kind()
        )));
    };
    let mut descr = None;
    let mut fortran = None;
    let mut shape = None;
    for (k, v) in pairs {
        let Value::Str(k) = k else {
            return Err(invalid(format!(
                "a header key is {}, not a string",
                k.kind()
            )));
        };
        match k.as_str() {
            "descr" => descr = Some(v),
            "fortran_order" => fortran = Some(v),
            "shape" => shape = Some(v),
            _ => {}
        }
    }
    let missing = |key: &str| invalid(format!("the header has no '{key}'"));
    let fortran = match fortran.ok_or_else(|| missing("fortran_order"))? {
        Value::Bool(b) => b,
        v => {
            return Err(invalid(format!(
                "'fortran_order' is {}, not True or False",
                v.kind()
            )))
        }
    };
    let Value::Seq(dims) = shape.ok_or_else(|| missing("shape"))? else {
        return Err(invalid("'shape' is not a tuple".to_string()));
    };
    let shown_shape = || {
        let parts: Vec<String> = dims
            .iter()
            .map(|d| match d {
                Value::Int(Some(n)) => n.to_string(),
                _ => "?".to_string(),
            })
            .collect();
        format!("({})", parts.join(", "))
    };
    let mut shape = Vec::with_capacity(dims.len());
    let mut count: Option<u64> = Some(1);
    for d in &dims {
        match d {
            Value::Int(Some(n)) => {
                shape.push(*n);
                count = count.and_then(|c| c.checked_mul(*n));
            }
            Value::Int(None) => count = None,
            Value::Negative => return Err(invalid("'shape' has a negative dimension".to_string())),
            v => {
                return Err(invalid(format!(
                    "a dimension of 'shape' is {}, not an integer",
                    v.kind()
                )))
            }
        }
    }
    if count.is_none() {
        return Err(HeaderError::TooLarge(shown_shape()));
    }
    let descr = match descr.ok_or_else(|| missing("descr"))? {
        Value::Str(s) => Descr::Plain(
            s.parse::<TypeStr>()
                .map_err(|e| invalid(format!("'descr' '{s}': {e}")))?,
        ),
        Value::Seq(fields) => {
            Descr::Other(format!("(a structured dtype of {} fields)", fields.len()))
        }
        v => {
            return Err(invalid(format!(
                "'descr' is {}, not a type string",
                v.kind()
            )))
        }
    };
    Ok(Header {
        descr,
        fortran,
        shape,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> Header {
        match parse_header(text) {
            Ok(h) => h,
            Err(HeaderError::Invalid(m) | HeaderError::TooLarge(m)) => panic!("{text}: {m}"),
        }
    }

    fn invalid(text: &str) -> String {
        match parse_header(text) {
            Err(HeaderError::Invalid(m)) => m,
            Err(HeaderError::TooLarge(m)) => panic!("{text}: too large {m}"),
            Ok(_) => panic!("{text}: accepted"),
        }
    }

    #[test]
    fn headers_numpy_writes_are_read() {
        let h = ok("{'descr': '<f8', 'fortran_order': False, 'shape': (1000,), }   \n");
        assert!(matches!(h.descr, Descr::Plain(ref t) if t.to_string() == "<f8"));
        assert!(!h.fortran);
        assert_eq!(h.shape, [1000]);
        let h =
            ok("{\"shape\": [3L, 2], \"fortran_order\": True, \"descr\": \">i2\", \"x\": None}");
        assert!(h.fortran);
        assert_eq!(h.shape, [3, 2]);
        assert_eq!(
            ok("{'descr': '<f8', 'fortran_order': False, 'shape': ()}").shape,
            Vec::<u64>::new()
        );
        let h = ok(
            "{'descr': [('a', '<u2'), ('b', '<f4', (2,))], 'fortran_order': False, 'shape': (4,)}",
        );
        assert!(matches!(h.descr, Descr::Other(ref s) if s.contains("2 fields")));
    }

    #[test]
    fn bad_headers_say_why() {
        assert!(invalid("[1, 2, 3]").contains("not a dict"));
        assert!(invalid("{'descr': '<f8', 'shape': (3,)}").contains("no 'fortran_order'"));
        assert!(
            invalid("{'descr': '<f8', 'fortran_order': 0, 'shape': (3,)}")
                .contains("not True or False")
        );
        assert!(
            invalid("{'descr': '<f8', 'fortran_order': False, 'shape': (-3,)}")
                .contains("negative")
        );
        assert!(
            invalid("{'descr': '<x8', 'fortran_order': False, 'shape': (3,)}")
                .contains("'descr' '<x8'")
        );
        assert!(invalid("{'descr': '<f8' 'fortran_order'}").contains("expected ','"));
        assert!(invalid("{'descr: 3}").contains("unterminated string"));
        assert!(invalid("{'descr': ((3,)}").contains("expected ','"));
        assert!(invalid("{} x").contains("text after"));
        assert!(invalid("{'a': 1.5}").contains("expected ','"));
        assert!(matches!(
            parse_header(
                "{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,)}"
            ),
            Err(HeaderError::TooLarge(_))
        ));
    }

    #[test]
    fn deep_nesting_is_refused_at_the_bound_and_read_below_it() {
        for open in ["[", "(", "{'k': "] {
            let close = match open {
                "[" => "]",
                "(" => ")",
                _ => "}",
            };
            let nest = |n: usize| {
                format!(
                    "{{'descr': {}'<f8'{}, 'fortran_order': False, 'shape': (1,)}}",
                    open.repeat(n),
                    close.repeat(n)
                )
            };
            // The dict is level 1: MAX_DEPTH - 1 more levels are read.
            let below = match parse_header(&nest(MAX_DEPTH - 1)) {
                Ok(_) => true,
                Err(HeaderError::Invalid(m)) => !m.contains("nest"),
                Err(HeaderError::TooLarge(_)) => false,
            };
            assert!(below, "{open}");
            for n in [MAX_DEPTH, 30, 100_000] {
                assert!(
                    invalid(&nest(n)).contains("nest more than 16 deep"),
                    "{open} {n}"
                );
            }
            // Unclosed, as an attacker would write it.
            assert!(invalid(&format!("{{'descr': {}", open.repeat(30))).contains("nest more"));
        }
    }
}
