//! Reading a CSV log: bytes in, named channels in SI out, or diagnostics located at the line
//! and column of the CSV.
//!
//! # Format (docs/IDENTIFICATION.md)
//! * UTF-8 text; a header row, then one row per sample. Lines starting with `#` and blank
//!   lines are skipped anywhere. Cells are separated by commas (or, when the header has no
//!   comma, by semicolons or tabs); a cell may be quoted with `"` (`""` inside a quoted cell is a
//!   quote). Whitespace around a cell is ignored.
//! * A header cell is a column name, optionally followed by its unit in brackets:
//!   `current [mA]`. The unit is parsed by the model language's own unit parser
//!   ([`plantc_dsl::units::parse_unit_text`]) and must have the column's dimension; `count`
//!   stands for one count of the model's encoder (`<joint>.position [count]`,
//!   `[count/s]`). No bracket means SI (s, A, rad, rad/s; m, m/s on a prismatic joint).
//! * Columns are found by name; [`ColumnSpec`] says which the experiment needs. A mapping
//!   `NAME=HEADER` (`--column`) reads column `NAME` from the header `HEADER`. Other columns are
//!   ignored, so a `plantc simulate` trace is a valid log.
//! * Every used cell is a finite number; `time` increases, and its intervals agree with their
//!   median within [`SAMPLE_TIME_TOLERANCE`] of it, which must agree with the model's sample
//!   time within the same tolerance.
//!
//! Invariant: [`read`] never panics, whatever the bytes: it is a pure function from bytes to a
//! [`Log`] or to diagnostics (the fuzz and property tests call it on arbitrary input). At most
//! [`MAX_DIAGNOSTICS`] diagnostics are returned; the last one then says how many were left
//! out.

use std::borrow::Cow;
use std::collections::BTreeMap;

use plantc_dsl::units::{Dimension, expect, parse_unit_text};
use plantc_dsl::{Diagnostic, Span, codes};

/// Largest relative deviation of a sample interval from the median interval, and of the
/// median interval from the model's sample time.
pub const SAMPLE_TIME_TOLERANCE: f64 = 0.01;
/// Most diagnostics one read returns.
pub const MAX_DIAGNOSTICS: usize = 12;

/// What a column measures, which fixes its SI unit and the dimension its header unit needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// s.
    Time,
    /// A.
    Current,
    /// rad (plane angle, dimensionless).
    Angle,
    /// rad/s.
    AngularVelocity,
    /// m.
    Length,
    /// m/s.
    LinearVelocity,
}

impl Quantity {
    fn dimension(self) -> Dimension {
        match self {
            Quantity::Time => Dimension::TIME,
            Quantity::Current => Dimension::CURRENT,
            Quantity::Angle => Dimension::NONE,
            Quantity::AngularVelocity => expect::ANGULAR_RATE.dimension,
            Quantity::Length => Dimension::LENGTH,
            Quantity::LinearVelocity => expect::VELOCITY.dimension,
        }
    }

    /// The SI unit, as written in a header.
    pub fn si_unit(self) -> &'static str {
        match self {
            Quantity::Time => "s",
            Quantity::Current => "A",
            Quantity::Angle => "rad",
            Quantity::AngularVelocity => "rad/s",
            Quantity::Length => "m",
            Quantity::LinearVelocity => "m/s",
        }
    }

    fn examples(self) -> &'static str {
        match self {
            Quantity::Time => "s, ms, us",
            Quantity::Current => "A, mA",
            Quantity::Angle => "rad, deg, rev, count",
            Quantity::AngularVelocity => "rad/s, deg/s, rpm, count/s",
            Quantity::Length => "m, mm, count",
            Quantity::LinearVelocity => "m/s, mm/s, count/s",
        }
    }

    fn is_prismatic(self) -> bool {
        matches!(self, Quantity::Length | Quantity::LinearVelocity)
    }
}

/// A column an experiment reads.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnSpec {
    /// Its name in the log format, e.g. `current` or `shoulder.position`.
    pub name: String,
    /// What it measures.
    pub quantity: Quantity,
    /// Whether the experiment needs it (optional columns are derived when absent).
    pub required: bool,
    /// Counts per revolution (per metre on a prismatic joint) of the encoder, for `[count]`.
    pub encoder_counts: Option<f64>,
}

/// How to read one log.
#[derive(Debug, Clone, Copy)]
pub struct ReadOptions<'a> {
    /// The columns the experiment reads; `time` must be among them.
    pub columns: &'a [ColumnSpec],
    /// `(NAME, HEADER)`: read column `NAME` from the header cell `HEADER`.
    pub mapping: &'a [(String, String)],
    /// The model's sample time, s.
    pub sample_time: f64,
    /// Fewest samples the experiment accepts.
    pub min_samples: usize,
    /// The experiment, for messages.
    pub experiment: &'a str,
}

/// A log read into SI channels.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    channels: BTreeMap<String, Vec<f64>>,
    /// The median sample interval, s.
    pub sample_time: f64,
    /// Span of each sample's row in the text, for diagnostics found later.
    pub row_spans: Vec<Span>,
    /// Span of the header row.
    pub header_span: Span,
}

impl Log {
    /// The samples of column `name`, in SI, if the log has it.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels.get(name).map(Vec::as_slice)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.row_spans.len()
    }

    /// True when the log has no samples (never, for a log [`read`] returned).
    pub fn is_empty(&self) -> bool {
        self.row_spans.is_empty()
    }

    /// Span of sample `index`'s row (the header's when out of range).
    pub fn row_span(&self, index: usize) -> Span {
        self.row_spans
            .get(index)
            .copied()
            .unwrap_or(self.header_span)
    }

    /// A log built directly from channels (tests and in-memory traces); row spans are empty
    /// placeholders.
    pub fn from_channels(channels: BTreeMap<String, Vec<f64>>, sample_time: f64) -> Self {
        let samples = channels.values().map(Vec::len).min().unwrap_or(0);
        Log {
            channels,
            sample_time,
            row_spans: vec![Span::new(0, 0); samples],
            header_span: Span::new(0, 0),
        }
    }
}

/// The text diagnostics of [`read`] refer to: the bytes, or their lossy UTF-8 conversion
/// (identical up to the first invalid sequence, which is where the error points).
pub fn text_of(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// One cell of a row: its text (unquoted) and its span.
struct Cell<'t> {
    text: Cow<'t, str>,
    span: Span,
}

/// Splits the line at `offset` (without its end of line) into cells.
fn cells(line: &str, offset: usize, separator: char) -> Vec<Cell<'_>> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut start = 0usize;
    loop {
        // Skip leading blanks.
        let mut cursor = start;
        while cursor < bytes.len() && (bytes[cursor] == b' ' || bytes[cursor] == b'\t') {
            if separator == '\t' && bytes[cursor] == b'\t' {
                break;
            }
            cursor += 1;
        }
        if cursor < bytes.len() && bytes[cursor] == b'"' {
            // Quoted cell: up to the closing quote; `""` is a quote.
            let mut text = String::new();
            let mut index = cursor + 1;
            let mut closed = false;
            while index < bytes.len() {
                if bytes[index] == b'"' {
                    if bytes.get(index + 1) == Some(&b'"') {
                        text.push('"');
                        index += 2;
                        continue;
                    }
                    closed = true;
                    index += 1;
                    break;
                }
                let character = line[index..].chars().next().unwrap_or(' ');
                text.push(character);
                index += character.len_utf8();
            }
            let end = index;
            // Anything up to the next separator belongs to the cell too.
            let next = line[end..].find(separator).map(|at| end + at);
            let stop = next.unwrap_or(line.len());
            if !closed || !line[end..stop].trim().is_empty() {
                text = line[cursor..stop].to_owned();
            }
            out.push(Cell {
                text: Cow::Owned(text.trim().to_owned()),
                span: Span::new(offset + cursor, offset + stop),
            });
            match next {
                Some(at) => start = at + separator.len_utf8(),
                None => break,
            }
        } else {
            let next = line[start..].find(separator).map(|at| start + at);
            let stop = next.unwrap_or(line.len());
            let raw = &line[start..stop];
            let trimmed_start = start + (raw.len() - raw.trim_start().len());
            let trimmed = raw.trim();
            out.push(Cell {
                text: Cow::Borrowed(trimmed),
                span: Span::new(
                    offset + trimmed_start,
                    offset + trimmed_start + trimmed.len(),
                ),
            });
            match next {
                Some(at) => start = at + separator.len_utf8(),
                None => break,
            }
        }
    }
    out
}

/// The lines of `text` that hold data: `(offset, line)` without the line end, skipping blank
/// lines and `#` comments.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0usize;
    text.split_inclusive('\n').filter_map(move |raw| {
        let start = offset;
        offset += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']);
        let line = if start == 0 {
            line.strip_prefix('\u{feff}').unwrap_or(line)
        } else {
            line
        };
        let shift = raw.len() - raw.trim_start_matches('\u{feff}').len();
        let shift = if start == 0 { shift } else { 0 };
        let trimmed = line.trim();
        (!trimmed.is_empty() && !trimmed.starts_with('#')).then_some((start + shift, line))
    })
}

/// A header cell split into name and bracketed unit.
struct HeaderCell {
    name: String,
    unit: Option<(String, Span)>,
    span: Span,
}

fn header_cell(cell: &Cell<'_>) -> HeaderCell {
    let text = cell.text.as_ref();
    if let (Some(open), true) = (text.find('['), text.ends_with(']')) {
        let name = text[..open].trim().to_owned();
        let unit_text = &text[open + 1..text.len() - 1];
        let leading = unit_text.len() - unit_text.trim_start().len();
        let unit = unit_text.trim().to_owned();
        // The span is exact for unquoted cells; for a quoted one it is the whole cell.
        let unit_span = if cell.span.end - cell.span.start == text.len() {
            let unit_start = cell.span.start + open + 1 + leading;
            Span::new(unit_start, unit_start + unit.len())
        } else {
            cell.span
        };
        HeaderCell {
            name,
            unit: Some((unit, unit_span)),
            span: cell.span,
        }
    } else {
        HeaderCell {
            name: text.to_owned(),
            unit: None,
            span: cell.span,
        }
    }
}

/// Collects diagnostics up to [`MAX_DIAGNOSTICS`].
struct Collector {
    diagnostics: Vec<Diagnostic>,
    left_out: usize,
}

impl Collector {
    fn new() -> Self {
        Collector {
            diagnostics: Vec::new(),
            left_out: 0,
        }
    }

    fn push(&mut self, diagnostic: Diagnostic) {
        if self.diagnostics.len() < MAX_DIAGNOSTICS {
            self.diagnostics.push(diagnostic);
        } else {
            self.left_out += 1;
        }
    }

    fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }

    fn finish(mut self) -> Vec<Diagnostic> {
        if self.left_out > 0
            && let Some(last) = self.diagnostics.last_mut()
        {
            last.notes.push(format!(
                "{} more problem{} of the log not shown",
                self.left_out,
                if self.left_out == 1 { "" } else { "s" }
            ));
        }
        self.diagnostics
    }
}

/// The SI scale of the unit `text` for `spec`, or the diagnostic: its spans shifted into
/// `span` when `span` holds exactly `text`, else `span` itself (a quoted cell, or `count`
/// replaced by a unit of another length, where offsets into the parsed text are not offsets
/// into the log).
fn unit_scale(text: &str, span: Span, spec: &ColumnSpec) -> Result<f64, Diagnostic> {
    let has_count = text
        .split(|c: char| !c.is_ascii_alphabetic())
        .any(|word| word == "count");
    let exact = !has_count && span.end - span.start == text.len();
    let located = |diagnostic: Diagnostic| {
        let shift = |inner: Span| {
            if exact {
                Span::new(
                    (span.start + inner.start).min(span.end),
                    (span.start + inner.end).min(span.end),
                )
            } else {
                span
            }
        };
        let mut diagnostic = diagnostic;
        diagnostic.code = codes::LOG_BAD_UNIT;
        diagnostic.primary.span = shift(diagnostic.primary.span);
        for label in &mut diagnostic.secondary {
            label.span = shift(label.span);
        }
        diagnostic
    };
    // `count` is one count of the model's encoder: evaluate the unit with `rad` (or `m`) in
    // its place and scale by the count's size.
    let (parsed_text, count_scale) = if has_count {
        let Some(counts) = spec.encoder_counts.filter(|counts| *counts > 0.0) else {
            return Err(Diagnostic::error(
                codes::LOG_BAD_UNIT,
                format!("`{}` is in encoder counts, but the model gives no encoder for it", spec.name),
                span,
            )
            .with_label("`count` needs the model's encoder")
            .with_help("give the position in rad or deg, or declare the encoder's `encoder_counts` in the model"));
        };
        let (replacement, scale) = if spec.quantity.is_prismatic() {
            ("m", 1.0 / counts)
        } else {
            ("rad", std::f64::consts::TAU / counts)
        };
        let replaced: Vec<String> = split_words(text)
            .into_iter()
            .map(|word| {
                if word == "count" {
                    replacement.to_owned()
                } else {
                    word.to_owned()
                }
            })
            .collect();
        let count_power = count_power(text);
        (replaced.concat(), scale.powi(count_power))
    } else {
        (text.to_owned(), 1.0)
    };
    let unit = parse_unit_text(&parsed_text).map_err(|diagnostic| located(*diagnostic))?;
    let expected = spec.quantity.dimension();
    if unit.dimension != expected {
        return Err(Diagnostic::error(
            codes::LOG_BAD_UNIT,
            format!(
                "`{}` must be in {} (a {}), but `{text}` is in {}",
                spec.name,
                spec.quantity.si_unit(),
                describe_dimension(spec.quantity),
                unit.dimension
            ),
            span,
        )
        .with_label(format!(
            "not a unit of {}",
            describe_dimension(spec.quantity)
        ))
        .with_help(format!("write one of {}", spec.quantity.examples())));
    }
    Ok(unit.scale() * count_scale)
}

/// The power of `count` in a unit (`count` 1, `count/s` 1, `count^2` 2); 1 if unclear.
fn count_power(text: &str) -> i32 {
    let Some(at) = text.find("count") else {
        return 1;
    };
    let after = &text[at + "count".len()..];
    after
        .strip_prefix('^')
        .and_then(|rest| {
            let digits: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '-')
                .collect();
            digits.parse::<i32>().ok()
        })
        .unwrap_or(1)
        .clamp(-4, 4)
}

/// Splits `text` into runs of letters and runs of other characters.
fn split_words(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut previous: Option<bool> = None;
    for (index, character) in text.char_indices() {
        let alphabetic = character.is_ascii_alphabetic();
        if previous.is_some_and(|was| was != alphabetic) {
            out.push(&text[start..index]);
            start = index;
        }
        previous = Some(alphabetic);
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    out
}

fn describe_dimension(quantity: Quantity) -> &'static str {
    match quantity {
        Quantity::Time => "time",
        Quantity::Current => "current",
        Quantity::Angle => "plane angle",
        Quantity::AngularVelocity => "angular velocity",
        Quantity::Length => "length",
        Quantity::LinearVelocity => "velocity",
    }
}

/// A used column: where its cells are and how to convert them.
struct Source {
    name: String,
    index: usize,
    scale: f64,
}

/// Reads a log (module docs). Never panics.
pub fn read(bytes: &[u8], options: &ReadOptions<'_>) -> Result<Log, Vec<Diagnostic>> {
    let mut problems = Collector::new();
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        Err(error) => {
            let text = text_of(bytes);
            let start = error.valid_up_to();
            let end = text[start..]
                .chars()
                .next()
                .map_or(start, |c| start + c.len_utf8());
            return Err(vec![
                Diagnostic::error(
                    codes::LOG_EMPTY,
                    "the log is not UTF-8 text",
                    Span::new(start, end),
                )
                .with_label(format!("invalid byte sequence at byte {start}"))
                .with_help("a log is a CSV text file; is this the right file?"),
            ]);
        }
    };
    let mut lines = content_lines(&text);
    let Some((header_offset, header_line)) = lines.next() else {
        return Err(vec![
            Diagnostic::error(
                codes::LOG_EMPTY,
                "the log has no header row",
                Span::new(0, text.len().min(1)),
            )
            .with_label("nothing but blank lines and comments")
            .with_help(format!(
                "the first row names the columns, e.g. `{}`",
                options
                    .columns
                    .iter()
                    .map(|spec| spec.name.as_str())
                    .collect::<Vec<_>>()
                    .join(",")
            )),
        ]);
    };
    let separator = if header_line.contains(',') {
        ','
    } else if header_line.contains(';') {
        ';'
    } else if header_line.contains('\t') {
        '\t'
    } else {
        ','
    };
    let header_span = Span::new(header_offset, header_offset + header_line.len());
    let headers: Vec<HeaderCell> = cells(header_line, header_offset, separator)
        .iter()
        .map(header_cell)
        .collect();
    let header_names: Vec<&str> = headers.iter().map(|cell| cell.name.as_str()).collect();
    // The mapping: every NAME must be a column of the experiment, every HEADER in the log.
    for (name, header) in options.mapping {
        if !options.columns.iter().any(|spec| spec.name == *name) {
            problems.push(
                Diagnostic::error(
                    codes::LOG_BAD_HEADER,
                    format!(
                        "`--column {name}={header}` names no column of the {} log",
                        options.experiment
                    ),
                    header_span,
                )
                .with_label("this log's header")
                .with_help(format!(
                    "the columns are {}",
                    options
                        .columns
                        .iter()
                        .map(|spec| format!("`{}`", spec.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            );
        } else if !header_names.contains(&header.as_str()) {
            problems.push(
                Diagnostic::error(
                    codes::LOG_BAD_HEADER,
                    format!("`--column {name}={header}`: the log has no column `{header}`"),
                    header_span,
                )
                .with_label(format!("no `{header}` in this header"))
                .with_help(format!("the header has {}", quoted_list(&header_names))),
            );
        }
    }
    let mut sources: Vec<Source> = Vec::new();
    for spec in options.columns {
        let header = options
            .mapping
            .iter()
            .find(|(name, _)| *name == spec.name)
            .map_or(spec.name.as_str(), |(_, header)| header.as_str());
        let matches: Vec<usize> = headers
            .iter()
            .enumerate()
            .filter(|(_, cell)| cell.name == header)
            .map(|(index, _)| index)
            .collect();
        match matches.as_slice() {
            [] => {
                if spec.required {
                    let mut diagnostic = Diagnostic::error(
                        codes::LOG_MISSING_COLUMN,
                        format!("the {} log has no column `{header}`", options.experiment),
                        header_span,
                    )
                    .with_label(format!("`{header}` is missing from this header"));
                    diagnostic = match plantc_dsl::suggest::did_you_mean(
                        header,
                        &header_names.iter().map(|name| (*name).to_owned()).collect::<Vec<_>>(),
                    ) {
                        Some(close) => diagnostic.with_help(format!(
                            "did you mean `{close}`? If that column holds `{}`, pass `--column {}={close}`",
                            spec.name, spec.name
                        )),
                        None => diagnostic.with_help(format!(
                            "add the column, or name the header that holds it with `--column {}=HEADER`",
                            spec.name
                        )),
                    };
                    problems.push(diagnostic);
                }
            }
            [index] => {
                let cell = &headers[*index];
                let scale = match &cell.unit {
                    None => Ok(1.0),
                    Some((unit, span)) => unit_scale(unit, *span, spec),
                };
                match scale {
                    Ok(scale) => sources.push(Source {
                        name: spec.name.clone(),
                        index: *index,
                        scale,
                    }),
                    Err(diagnostic) => problems.push(diagnostic),
                }
            }
            [first, second, ..] => problems.push(
                Diagnostic::duplicate(
                    format!("the log has two columns named `{header}`"),
                    headers[*second].span,
                    headers[*first].span,
                    "named",
                )
                .with_help("rename one of them, or choose one with `--column NAME=HEADER`"),
            ),
        }
    }
    if !problems.is_empty() {
        return Err(problems.finish());
    }
    // The rows.
    let mut channels: Vec<Vec<f64>> = vec![Vec::new(); sources.len()];
    let mut row_spans = Vec::new();
    for (offset, line) in lines {
        let row = cells(line, offset, separator);
        let span = Span::new(offset, offset + line.len());
        if row.len() != headers.len() {
            problems.push(
                Diagnostic::error(
                    codes::LOG_ROW_LENGTH,
                    format!(
                        "this row has {} cell{}, the header {}",
                        row.len(),
                        if row.len() == 1 { "" } else { "s" },
                        headers.len()
                    ),
                    span,
                )
                .with_label(format!("{} cells", row.len()))
                .with_secondary(header_span, format!("{} columns", headers.len()))
                .with_help("every row needs one value per column; is the file cut off or a separator missing?"),
            );
            continue;
        }
        let mut valid = true;
        for (channel, source) in channels.iter_mut().zip(&sources) {
            let cell = &row[source.index];
            match cell.text.parse::<f64>() {
                Ok(value) if value.is_finite() => channel.push(value * source.scale),
                Ok(value) => {
                    valid = false;
                    problems.push(
                        Diagnostic::error(
                            codes::LOG_NOT_FINITE,
                            format!("`{}` is {value} here", source.name),
                            cell.span,
                        )
                        .with_label("not a finite number")
                        .with_help("identification needs every sample; cut the log before the sensor failed, or drop the row"),
                    );
                }
                Err(_) => {
                    valid = false;
                    let found = if cell.text.is_empty() {
                        "an empty cell".to_owned()
                    } else {
                        format!("`{}`", truncate(&cell.text, 24))
                    };
                    problems.push(
                        Diagnostic::error(
                            codes::LOG_NOT_A_NUMBER,
                            format!("`{}` is not a number here: {found}", source.name),
                            if cell.span.start == cell.span.end { span } else { cell.span },
                        )
                        .with_label("expected a number")
                        .with_help("write numbers like `0.0125` or `-1.5e-3`; units belong in the header, e.g. `current [mA]`"),
                    );
                }
            }
        }
        if valid {
            row_spans.push(span);
        } else {
            // Keep the channels of equal length.
            for channel in &mut channels {
                channel.truncate(row_spans.len());
            }
        }
    }
    if !problems.is_empty() {
        return Err(problems.finish());
    }
    let samples = row_spans.len();
    if samples < options.min_samples.max(3) {
        return Err(vec![
            Diagnostic::error(
                codes::LOG_TOO_SHORT,
                format!(
                    "the log has {samples} sample{}; the {} experiment needs at least {}",
                    if samples == 1 { "" } else { "s" },
                    options.experiment,
                    options.min_samples.max(3)
                ),
                row_spans.last().copied().unwrap_or(header_span),
            )
            .with_label("the last sample")
            .with_help("log the whole experiment (docs/IDENTIFICATION.md gives its length)"),
        ]);
    }
    let mut by_name: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (source, channel) in sources.iter().zip(channels) {
        by_name.insert(source.name.clone(), channel);
    }
    let sample_time = check_time(
        by_name.get("time").map(Vec::as_slice).unwrap_or(&[]),
        &row_spans,
        options.sample_time,
    )?;
    Ok(Log {
        channels: by_name,
        sample_time,
        row_spans,
        header_span,
    })
}

/// Checks that time increases at a regular interval equal to the model's; returns the median
/// interval.
fn check_time(time: &[f64], rows: &[Span], model_sample_time: f64) -> Result<f64, Vec<Diagnostic>> {
    let mut problems = Collector::new();
    let intervals: Vec<f64> = time.windows(2).map(|pair| pair[1] - pair[0]).collect();
    for (index, interval) in intervals.iter().enumerate() {
        if interval.is_nan() || *interval <= 0.0 {
            problems.push(
                Diagnostic::error(
                    codes::LOG_TIME,
                    format!(
                        "time does not increase: {} s after {} s",
                        time[index + 1],
                        time[index]
                    ),
                    rows[index + 1],
                )
                .with_label("not later than the row before")
                .with_secondary(rows[index], "the row before")
                .with_help("rows must be in time order, one per sample, without repeats; was the log appended to or wrapped?"),
            );
        }
    }
    if !problems.is_empty() {
        return Err(problems.finish());
    }
    let mut sorted = intervals.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted
        .get(sorted.len() / 2)
        .copied()
        .unwrap_or(model_sample_time);
    let tolerance = SAMPLE_TIME_TOLERANCE * median;
    let irregular: Vec<usize> = (0..intervals.len())
        .filter(|&index| (intervals[index] - median).abs() > tolerance)
        .collect();
    if let Some(&first) = irregular.first() {
        let mut diagnostic = Diagnostic::error(
            codes::LOG_TIME,
            format!(
                "the samples are not equally spaced: {:.6} s here, {:.6} s typically",
                intervals[first], median
            ),
            rows[first + 1],
        )
        .with_label(format!(
            "{:+.1} % from the typical interval",
            100.0 * (intervals[first] / median - 1.0)
        ))
        .with_secondary(rows[first], "the row before")
        .with_help(format!(
            "intervals may differ from their median by at most {} %; log at a fixed rate without dropped samples",
            100.0 * SAMPLE_TIME_TOLERANCE
        ));
        if irregular.len() > 1 {
            diagnostic = diagnostic.with_note(format!(
                "{} intervals in all are irregular",
                irregular.len()
            ));
        }
        return Err(vec![diagnostic]);
    }
    if (median - model_sample_time).abs() > SAMPLE_TIME_TOLERANCE * model_sample_time {
        return Err(vec![
            Diagnostic::error(
                codes::LOG_SAMPLE_TIME,
                format!(
                    "the log is sampled every {} s, the model every {} s",
                    plantc_dsl::number::format_significant(median, 6),
                    plantc_dsl::number::format_significant(model_sample_time, 6)
                ),
                rows[1],
            )
            .with_label("the second sample")
            .with_secondary(rows[0], "the first sample")
            .with_help("log at the model's sample time (or correct the model's `sample_time`); is the time column in the unit its header says?"),
        ]);
    }
    Ok(median)
}

fn quoted_list(names: &[&str]) -> String {
    names
        .iter()
        .take(20)
        .map(|name| format!("`{name}`"))
        .collect::<Vec<_>>()
        .join(", ")
        + if names.len() > 20 { ", …" } else { "" }
}

fn truncate(text: &str, characters: usize) -> String {
    if text.chars().count() <= characters {
        text.to_owned()
    } else {
        text.chars().take(characters).collect::<String>() + "…"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain_columns() -> Vec<ColumnSpec> {
        let spec = |name: &str, quantity, required| ColumnSpec {
            name: name.into(),
            quantity,
            required,
            encoder_counts: Some(4096.0),
        };
        vec![
            spec("time", Quantity::Time, true),
            spec("current", Quantity::Current, true),
            spec("motor_position", Quantity::Angle, true),
            spec("motor_velocity", Quantity::AngularVelocity, false),
        ]
    }

    fn read_text(text: &str, mapping: &[(String, String)]) -> Result<Log, Vec<Diagnostic>> {
        let columns = chain_columns();
        read(
            text.as_bytes(),
            &ReadOptions {
                columns: &columns,
                mapping,
                sample_time: 1e-3,
                min_samples: 3,
                experiment: "free-run",
            },
        )
    }

    #[test]
    fn a_bad_unit_is_located_on_character_boundaries_of_the_header() {
        // Found by the `log` fuzz target: offsets into `rad/Ωs` (the unit with `count`
        // replaced) were shifted into `count/Ωs`, and a quoted cell's unit was located by
        // its length from the cell's opening quote; both split the `Ω`.
        let mapped = [("current".to_owned(), "ΩI".to_owned())];
        for (header, mapping) in [
            ("time,current,motor_position [count/Ωs]", &[][..]),
            (
                "time,current,motor_position,motor_velocity [count/Ω]",
                &[][..],
            ),
            ("time,\"ΩI [ms]\",motor_position", &mapped[..]),
            ("time,\"current [Ωs]\",motor_position", &[][..]),
        ] {
            let text = format!("{header}\n0,1,0\n0.001,1,0\n0.002,1,0\n");
            let diagnostics = read_text(&text, mapping).expect_err("a bad unit");
            assert!(
                diagnostics.iter().any(|d| d.code == codes::LOG_BAD_UNIT),
                "{header}: {diagnostics:?}"
            );
            for diagnostic in &diagnostics {
                for label in std::iter::once(&diagnostic.primary).chain(&diagnostic.secondary) {
                    let span = label.span;
                    assert!(span.end <= header.len(), "{header}: {span:?}");
                    assert!(
                        text.is_char_boundary(span.start) && text.is_char_boundary(span.end),
                        "{header}: {span:?} splits a character"
                    );
                }
            }
        }
    }

    #[test]
    fn units_in_brackets_convert_to_si_and_extra_columns_are_ignored() {
        let text = "# logged by the drive\ntime [ms], current [mA],motor_position [count],other\n\
                    0,100,0,x\n1,200,1024,y\n\n2,300,2048,z\n";
        let log = read_text(text, &[]).expect("reads");
        assert_eq!(log.len(), 3);
        assert_eq!(log.channel("time").expect("time"), &[0.0, 1e-3, 2e-3]);
        assert_eq!(log.channel("current").expect("current"), &[0.1, 0.2, 0.3]);
        let position = log.channel("motor_position").expect("position");
        assert!((position[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(log.channel("motor_velocity").is_none());
        assert!((log.sample_time - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn a_mapping_reads_a_column_from_another_header_and_quotes_are_allowed() {
        let text = "\"t [s]\";I;theta [deg];\"motor_velocity [rpm]\"\n0;1;0;60\n0.001;1;1;60\n0.002;1;2;60\n";
        let mapping = vec![
            ("time".to_owned(), "t".to_owned()),
            ("current".to_owned(), "I".to_owned()),
            ("motor_position".to_owned(), "theta".to_owned()),
        ];
        let log = read_text(text, &mapping).expect("reads");
        let velocity = log.channel("motor_velocity").expect("velocity");
        assert!((velocity[0] - std::f64::consts::TAU).abs() < 1e-12);
        let position = log.channel("motor_position").expect("position");
        assert!((position[2] - 2.0_f64.to_radians()).abs() < 1e-15);
    }

    fn first_error(text: &str) -> (Diagnostic, String) {
        let diagnostics = read_text(text, &[]).expect_err("rejected");
        let first = diagnostics[0].clone();
        let located = text[first.primary.span.range()].to_owned();
        (first, located)
    }

    #[test]
    fn bad_cells_and_headers_are_located() {
        let (error, at) =
            first_error("time,current,motor_position\n0,1,0\n0.001,abc,0\n0.002,1,0\n");
        assert_eq!(error.code, codes::LOG_NOT_A_NUMBER);
        assert_eq!(at, "abc");
        let (error, at) =
            first_error("time,current,motor_position\n0,1,0\n0.001,NaN,0\n0.002,1,0\n");
        assert_eq!(error.code, codes::LOG_NOT_FINITE);
        assert_eq!(at, "NaN");
        let (error, at) =
            first_error("time,current,motor_position\n0,1,0\n0.001,inf,0\n0.002,1,0\n");
        assert_eq!(error.code, codes::LOG_NOT_FINITE);
        assert_eq!(at, "inf");
        let (error, _) = first_error("time,curent,motor_position\n0,1,0\n");
        assert_eq!(error.code, codes::LOG_MISSING_COLUMN);
        assert!(
            error.help.as_deref().unwrap_or("").contains("curent"),
            "{error:?}"
        );
        let (error, at) = first_error("time,current [N*m],motor_position\n0,1,0\n");
        assert_eq!(error.code, codes::LOG_BAD_UNIT);
        assert_eq!(at, "N*m");
        let (error, at) = first_error("time,current [mAA],motor_position\n0,1,0\n");
        assert_eq!(error.code, codes::LOG_BAD_UNIT);
        assert_eq!(at, "mAA");
        let (error, _) = first_error("time,current,current,motor_position\n0,1,1,0\n");
        assert_eq!(error.code, codes::DUPLICATE);
        let (error, at) = first_error("time,current,motor_position\n0,1,0\n0.001,1\n0.002,1,0\n");
        assert_eq!(error.code, codes::LOG_ROW_LENGTH);
        assert_eq!(at, "0.001,1");
        let (error, _) = first_error("time,current,motor_position\n0,1,0\n");
        assert_eq!(error.code, codes::LOG_TOO_SHORT);
        let (error, _) = first_error("# only a comment\n\n");
        assert_eq!(error.code, codes::LOG_EMPTY);
    }

    #[test]
    fn time_must_increase_regularly_at_the_models_rate() {
        let (error, at) =
            first_error("time,current,motor_position\n0,1,0\n0.001,1,0\n0.001,1,0\n0.002,1,0\n");
        assert_eq!(error.code, codes::LOG_TIME);
        assert_eq!(at, "0.001,1,0");
        let (error, at) = first_error(
            "time,current,motor_position\n0,1,0\n0.001,1,0\n0.002,1,0\n0.0035,1,0\n0.0045,1,0\n0.0055,1,0\n",
        );
        assert_eq!(error.code, codes::LOG_TIME);
        assert_eq!(at, "0.0035,1,0");
        let (error, _) =
            first_error("time,current,motor_position\n0,1,0\n0.002,1,0\n0.004,1,0\n0.006,1,0\n");
        assert_eq!(error.code, codes::LOG_SAMPLE_TIME);
        // Jitter within the tolerance is accepted.
        assert!(
            read_text(
                "time,current,motor_position\n0,1,0\n0.001005,1,0\n0.002,1,0\n0.003,1,0\n",
                &[]
            )
            .is_ok()
        );
    }

    #[test]
    fn invalid_utf8_and_bad_mappings_are_errors() {
        let columns = chain_columns();
        let options = ReadOptions {
            columns: &columns,
            mapping: &[],
            sample_time: 1e-3,
            min_samples: 3,
            experiment: "free-run",
        };
        let errors = read(b"time,current\n0,\xff\n", &options).expect_err("not utf-8");
        assert_eq!(errors[0].code, codes::LOG_EMPTY);
        // Located in the text diagnostics are rendered against (`text_of`), where the bad byte
        // is the three-byte replacement character.
        assert_eq!(errors[0].primary.span, Span::new(15, 18));
        let mapping = vec![("torque".to_owned(), "x".to_owned())];
        let errors = read_text("time,current,motor_position\n0,1,0\n", &mapping).expect_err("bad");
        assert_eq!(errors[0].code, codes::LOG_BAD_HEADER);
        let mapping = vec![("current".to_owned(), "I_motor".to_owned())];
        let errors = read_text("time,current,motor_position\n0,1,0\n", &mapping).expect_err("bad");
        assert_eq!(errors[0].code, codes::LOG_BAD_HEADER);
    }

    #[test]
    fn many_bad_cells_are_summarised() {
        let mut text = String::from("time,current,motor_position\n");
        for k in 0..100 {
            text.push_str(&format!("{},x,0\n", k as f64 * 1e-3));
        }
        let errors = read_text(&text, &[]).expect_err("bad");
        assert_eq!(errors.len(), MAX_DIAGNOSTICS);
        assert!(errors[MAX_DIAGNOSTICS - 1].notes[0].starts_with("88 more"));
    }
}
