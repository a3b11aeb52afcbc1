//! `--set KEY=VALUE` overrides, applied to the parsed TOML table before it is deserialised, so
//! an override goes through exactly the same type checks and validation as the file itself.

use toml::{Table, Value};

/// One parsed `--set KEY=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given, for error messages.
    pub arg: String,
    /// The dotted key, as given (`fluid.blocks[0].y`).
    pub key: String,
    path: Vec<Segment>,
    value: Value,
}

#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

impl Override {
    /// Parses `KEY=VALUE`. KEY is a dotted path of bare TOML keys, each optionally followed by
    /// `[N]` indexes into an existing array. VALUE is a TOML value (`0.004`, `[0, -9.81]`,
    /// `true`, `{ x = [0, 1], y = [0, 0.5] }`); anything else that does not start like an array,
    /// table or quoted string is taken as a bare string, so `time.integrator=rk4` works.
    pub fn parse(arg: &str) -> Result<Override, String> {
        let Some((key, raw)) = arg.split_once('=') else {
            return Err(format!("--set {arg}: missing '=': expected --set KEY=VALUE"));
        };
        let key = key.trim();
        let path = parse_key(key).map_err(|m| format!("--set {arg}: {m}"))?;
        let value = parse_value(raw.trim()).map_err(|m| format!("--set {arg}: {m}"))?;
        Ok(Override { arg: arg.to_string(), key: key.to_string(), path, value })
    }

    /// Sets the value in `table`, creating missing intermediate tables (optional sections such
    /// as `[init]` may be absent from the file).
    pub fn apply(&self, table: &mut Table) -> Result<(), String> {
        let mut root = Value::Table(std::mem::take(table));
        let result = set(&mut root, &self.path, self.value.clone(), "");
        if let Value::Table(t) = root {
            *table = t;
        }
        result.map_err(|m| format!("--set {}: {m}", self.arg))
    }

    /// Whether this override wrote `field` or something inside it or containing it, so that a
    /// later error at `field` can be blamed on it.
    pub fn touches(&self, field: &str) -> bool {
        let (a, b) = if self.key.len() <= field.len() {
            (self.key.as_str(), field)
        } else {
            (field, self.key.as_str())
        };
        !a.is_empty()
            && b.starts_with(a)
            && matches!(b.as_bytes().get(a.len()), None | Some(b'.') | Some(b'['))
    }
}

fn parse_key(key: &str) -> Result<Vec<Segment>, String> {
    let bad = || {
        format!(
            "bad key `{key}`: expected a dotted path of names of letters, digits, '_' and '-', \
             like resolution.dx or fluid.blocks[0].x"
        )
    };
    let mut path = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let bare =
            |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !bare(name) {
            return Err(bad());
        }
        path.push(Segment::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(bad)?;
            let index = rest[1..close].parse::<usize>().map_err(|_| bad())?;
            path.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(bad());
            }
        }
    }
    Ok(path)
}

fn parse_value(raw: &str) -> Result<Value, String> {
    match format!("v = {raw}").parse::<Table>() {
        Ok(mut t) if t.len() == 1 && t.contains_key("v") => Ok(t.remove("v").unwrap()),
        Err(e) if raw.starts_with(['[', '{', '"', '\'']) => {
            let first = e.message().lines().next().unwrap_or("").trim().to_string();
            Err(format!("VALUE `{raw}` is not a valid TOML value: {first}"))
        }
        _ => Ok(Value::String(raw.to_string())),
    }
}

fn set(node: &mut Value, path: &[Segment], value: Value, walked: &str) -> Result<(), String> {
    let Some((head, rest)) = path.split_first() else {
        *node = value;
        return Ok(());
    };
    match head {
        Segment::Key(k) => {
            let here = if walked.is_empty() { k.clone() } else { format!("{walked}.{k}") };
            let Value::Table(t) = node else {
                return Err(format!("`{walked}` is {}, not a table", kind(node)));
            };
            if rest.is_empty() {
                t.insert(k.clone(), value);
                return Ok(());
            }
            let child = t.entry(k.clone()).or_insert_with(|| Value::Table(Table::new()));
            set(child, rest, value, &here)
        }
        Segment::Index(i) => {
            let here = format!("{walked}[{i}]");
            let Value::Array(a) = node else {
                return Err(format!("`{walked}` is {}, not an array", kind(node)));
            };
            let len = a.len();
            let Some(child) = a.get_mut(*i) else {
                return Err(format!("`{walked}` has {len} entries: no [{i}]"));
            };
            set(child, rest, value, &here)
        }
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}
