//! The reader of docs/state-tables.md, the FMI state tables transcribed from the standard. Plain
//! Rust with no dependency, so that both readers share it: `build.rs` (`#[path]`), which
//! generates the layer's masks from the tables, and `tests/state_tables.rs`, which calls every
//! function in every state through the C ABI and checks each cell.
//!
//! Its indexing is of the document's own rows, checked by their cell counts; it is never called
//! through the C ABI, so issue 37's lint (src/fmi/mod.rs) leaves it be.
#![allow(clippy::indexing_slicing, reason = "reads docs/state-tables.md for build.rs and the tests, never input from a master")]

/// One table: an FMI version and interface, its states (the column headers, [`Fsm`] variant
/// names) and a row per function.
///
/// [`Fsm`]: super::state::Fsm
#[derive(Debug, Clone)]
pub struct Table {
    /// 2 or 3.
    pub version: u8,
    /// "cs" or "me".
    pub interface: String,
    pub states: Vec<String>,
    pub rows: Vec<Row>,
}

#[derive(Debug, Clone)]
pub struct Row {
    /// The layer's operation (shared by both versions where the call is the same).
    pub op: String,
    /// The C function's name.
    pub function: String,
    /// One cell per state: "x", a footnote number (allowed for the variables it names), or "-".
    pub cells: Vec<String>,
    pub clause: String,
}

impl Row {
    /// Is the call allowed in state `k` (a column of the table)?
    pub fn allowed(&self, k: usize) -> bool {
        self.cells[k] != "-"
    }
}

impl Table {
    pub fn row(&self, op: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.op == op)
    }
}

fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split('|').map(|c| c.trim().to_string()).collect()
}

/// Every table of the document: each follows a `<!-- state-table fmiV cs|me -->` line, then its
/// header `| op | function | <states> | clause |`, a separator and its rows.
pub fn parse(doc: &str) -> Result<Vec<Table>, String> {
    let mut tables = Vec::new();
    let mut lines = doc.lines().enumerate().peekable();
    while let Some((n, line)) = lines.next() {
        let Some(tag) = line.trim().strip_prefix("<!-- state-table ").and_then(|t| t.strip_suffix("-->")) else {
            continue;
        };
        let words: Vec<&str> = tag.split_whitespace().collect();
        let (version, interface) = match words.as_slice() {
            ["fmi2", i @ ("cs" | "me")] => (2, i.to_string()),
            ["fmi3", i @ ("cs" | "me")] => (3, i.to_string()),
            _ => return Err(format!("line {}: bad table tag '{tag}'", n + 1)),
        };
        let header = lines.next().map(|(_, l)| cells(l)).ok_or("table without header")?;
        if header.len() < 4 || header[0] != "op" || header[1] != "function" || header.last().map(String::as_str) != Some("clause") {
            return Err(format!("line {}: header must be | op | function | states... | clause |", n + 2));
        }
        let states = header[2..header.len() - 1].to_vec();
        lines.next(); // the |---| separator
        let mut rows = Vec::new();
        while let Some((m, l)) = lines.peek() {
            if !l.trim_start().starts_with('|') {
                break;
            }
            let c = cells(l);
            if c.len() != header.len() {
                return Err(format!("line {}: {} cells, the header has {}", m + 1, c.len(), header.len()));
            }
            let row_cells = c[2..c.len() - 1].to_vec();
            if let Some(bad) = row_cells.iter().find(|x| !(x.as_str() == "x" || x.as_str() == "-" || x.parse::<u8>().is_ok())) {
                return Err(format!("line {}: cell '{bad}' is none of x, -, a footnote number", m + 1));
            }
            if rows.iter().any(|r: &Row| r.op == c[0]) {
                return Err(format!("line {}: {} twice in one table", m + 1, c[0]));
            }
            rows.push(Row { op: c[0].clone(), function: c[1].clone(), cells: row_cells, clause: c[c.len() - 1].clone() });
            lines.next();
        }
        tables.push(Table { version, interface, states, rows });
    }
    Ok(tables)
}
