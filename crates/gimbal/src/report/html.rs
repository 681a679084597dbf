//! Self-contained HTML reports: one file, inline SVG figures, a small inline stylesheet that reads
//! well on screen and prints well; no network, no external stylesheet, script or font.
//!
//! A [`Report`] is a title and a list of [`Block`]s: numbered section headings, paragraphs,
//! lists, definition lists (settings), [`Table`]s, figures with captions, and note / warning
//! boxes. All text is HTML-escaped; only the SVG of figures rendered by [`super::plot`] is
//! inserted as markup.

use super::plot::{Figure, Svg};
use crate::error::Result;
use crate::format::sig;
use std::fmt::Write as _;
use std::path::Path;

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A piece of running text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Inline {
    /// Plain text.
    Plain(String),
    /// Code, symbols, file names: monospace.
    Code(String),
    /// Strong emphasis.
    Strong(String),
    /// A link; `href` is escaped like any text (use relative paths or `#ids`: a report opened from
    /// disk has no network).
    Link {
        /// Link text.
        text: String,
        /// Target.
        href: String,
    },
}

/// Running text: a sequence of [`Inline`]s.
///
/// `Text::from("a `code` b")` reads backticks as code spans; [`Text::plain`] takes the string
/// literally.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub(crate) struct Text(pub Vec<Inline>);

impl Text {
    /// Empty text.
    pub(crate) fn new() -> Self {
        Text(Vec::new())
    }

    /// Text taken literally (no backtick markup).
    pub(crate) fn plain(s: impl Into<String>) -> Self {
        Text(vec![Inline::Plain(s.into())])
    }

    /// Parses backtick code spans: ``"the gain `K_1` of eq 48"``. An unpaired backtick is kept.
    pub(crate) fn parse(s: &str) -> Self {
        let mut parts = Vec::new();
        let mut rest = s;
        while let Some(a) = rest.find('`') {
            match rest[a + 1..].find('`') {
                Some(b) => {
                    if a > 0 {
                        parts.push(Inline::Plain(rest[..a].to_string()));
                    }
                    parts.push(Inline::Code(rest[a + 1..a + 1 + b].to_string()));
                    rest = &rest[a + 2 + b..];
                }
                None => break,
            }
        }
        if !rest.is_empty() {
            parts.push(Inline::Plain(rest.to_string()));
        }
        Text(parts)
    }

    /// Appends plain text (backticks read as code, as in [`Text::parse`]).
    pub(crate) fn push(mut self, s: &str) -> Self {
        self.0.extend(Text::parse(s).0);
        self
    }

    /// Appends a code span.
    pub(crate) fn code(mut self, s: impl Into<String>) -> Self {
        self.0.push(Inline::Code(s.into()));
        self
    }

    /// Appends strongly emphasised text.
    pub(crate) fn strong(mut self, s: impl Into<String>) -> Self {
        self.0.push(Inline::Strong(s.into()));
        self
    }

    /// Appends a link.
    pub(crate) fn link(mut self, text: impl Into<String>, href: impl Into<String>) -> Self {
        self.0.push(Inline::Link { text: text.into(), href: href.into() });
        self
    }

    /// The text without markup.
    pub(crate) fn to_plain(&self) -> String {
        self.0
            .iter()
            .map(|i| match i {
                Inline::Plain(s) | Inline::Code(s) | Inline::Strong(s) => s.as_str(),
                Inline::Link { text, .. } => text.as_str(),
            })
            .collect()
    }

    fn render(&self, out: &mut String) {
        for i in &self.0 {
            match i {
                Inline::Plain(s) => out.push_str(&escape(s)),
                Inline::Code(s) => {
                    let _ = write!(out, "<code>{}</code>", escape(s));
                }
                Inline::Strong(s) => {
                    let _ = write!(out, "<strong>{}</strong>", escape(s));
                }
                Inline::Link { text, href } => {
                    let _ = write!(out, "<a href=\"{}\">{}</a>", escape(href), escape(text));
                }
            }
        }
    }
}

impl From<&str> for Text {
    fn from(s: &str) -> Self {
        Text::parse(s)
    }
}

impl From<String> for Text {
    fn from(s: String) -> Self {
        Text::parse(&s)
    }
}

impl From<&String> for Text {
    fn from(s: &String) -> Self {
        Text::parse(s)
    }
}

/// A highlight for a table cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) enum Mark {
    /// No highlight.
    #[default]
    None,
    /// Better (green).
    Good,
    /// Worse, or failing a check (red).
    Bad,
    /// De-emphasised (grey): reference values, values not applicable.
    Muted,
    /// Bold.
    Strong,
}

/// A table cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Cell {
    /// Content.
    pub text: Text,
    /// Right-aligned with tabular figures.
    pub numeric: bool,
    /// Header cell (`<th>`): in the head, or a row label in the body.
    pub header: bool,
    /// Columns spanned.
    pub colspan: u32,
    /// Rows spanned.
    pub rowspan: u32,
    /// Highlight.
    pub mark: Mark,
    /// Tooltip (the exact value, say).
    pub title: Option<String>,
}

impl Cell {
    /// A text cell.
    pub(crate) fn text(t: impl Into<Text>) -> Self {
        Cell {
            text: t.into(),
            numeric: false,
            header: false,
            colspan: 1,
            rowspan: 1,
            mark: Mark::None,
            title: None,
        }
    }

    /// A header cell.
    pub(crate) fn head(t: impl Into<Text>) -> Self {
        Cell { header: true, ..Cell::text(t) }
    }

    /// A header cell over a column of numbers (right-aligned like them).
    pub(crate) fn head_num(t: impl Into<Text>) -> Self {
        Cell { header: true, numeric: true, ..Cell::text(t) }
    }

    /// A number with 4 significant digits in the paper's style (`0.01881`, `3.507e-5`); the
    /// tooltip holds the full value.
    pub(crate) fn num(v: f64) -> Self {
        Cell::num_sig(v, 4)
    }

    /// A number with `digits` significant digits.
    pub(crate) fn num_sig(v: f64, digits: usize) -> Self {
        Cell { numeric: true, title: Some(format!("{v:e}")), ..Cell::text(Text::plain(sig(v, digits))) }
    }

    /// A number already formatted (right-aligned).
    pub(crate) fn num_str(s: impl Into<String>) -> Self {
        Cell { numeric: true, ..Cell::text(Text::plain(s)) }
    }

    /// An empty cell.
    pub(crate) fn empty() -> Self {
        Cell::text(Text::new())
    }

    /// Spans `n` columns.
    pub(crate) fn span(mut self, n: u32) -> Self {
        self.colspan = n.max(1);
        self
    }

    /// Spans `n` rows.
    pub(crate) fn rows(mut self, n: u32) -> Self {
        self.rowspan = n.max(1);
        self
    }

    /// Sets the highlight.
    pub(crate) fn mark(mut self, m: Mark) -> Self {
        self.mark = m;
        self
    }

    fn render(&self, out: &mut String, in_head: bool) {
        let tag = if self.header || in_head { "th" } else { "td" };
        let mut classes = Vec::new();
        if self.numeric {
            classes.push("num");
        }
        match self.mark {
            Mark::None => {}
            Mark::Good => classes.push("good"),
            Mark::Bad => classes.push("bad"),
            Mark::Muted => classes.push("muted"),
            Mark::Strong => classes.push("strong"),
        }
        let _ = write!(out, "<{tag}");
        if self.header && !in_head {
            out.push_str(" scope=\"row\"");
        }
        if !classes.is_empty() {
            let _ = write!(out, " class=\"{}\"", classes.join(" "));
        }
        if self.colspan > 1 {
            let _ = write!(out, " colspan=\"{}\"", self.colspan);
        }
        if self.rowspan > 1 {
            let _ = write!(out, " rowspan=\"{}\"", self.rowspan);
        }
        if let Some(t) = &self.title {
            let _ = write!(out, " title=\"{}\"", escape(t));
        }
        out.push('>');
        self.text.render(out);
        let _ = write!(out, "</{tag}>");
    }
}

/// A table: caption above, header rows, body rows, an optional note below.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub(crate) struct Table {
    /// Caption (after the automatic `Table N.`, or after [`Table::label`]).
    pub caption: Text,
    /// A label in place of the automatic `Table N.` (e.g. `Paper's Table 2.`); a labelled table
    /// does not take a number.
    pub label: Option<String>,
    /// Header rows (several for grouped columns, with [`Cell::span`]).
    pub head: Vec<Vec<Cell>>,
    /// Body rows.
    pub rows: Vec<Vec<Cell>>,
    /// A note under the table: sources, units, how a ratio is formed.
    pub note: Option<Text>,
    /// Anchor id, for links to the table.
    pub id: Option<String>,
}

impl Table {
    /// A table with a caption.
    pub(crate) fn new(caption: impl Into<Text>) -> Self {
        Table { caption: caption.into(), ..Table::default() }
    }

    /// Adds a header row.
    pub(crate) fn header(mut self, row: Vec<Cell>) -> Self {
        self.head.push(row);
        self
    }

    /// Adds a header row of plain labels.
    pub(crate) fn columns(self, labels: &[&str]) -> Self {
        self.header(labels.iter().map(|l| Cell::head(*l)).collect())
    }

    /// Adds a header row: the first label over the row labels, the others over columns of
    /// numbers (right-aligned).
    pub(crate) fn num_columns(self, labels: &[&str]) -> Self {
        self.header(
            labels
                .iter()
                .enumerate()
                .map(|(i, l)| if i == 0 { Cell::head(*l) } else { Cell::head_num(*l) })
                .collect(),
        )
    }

    /// Adds a body row.
    pub(crate) fn row(mut self, row: Vec<Cell>) -> Self {
        self.rows.push(row);
        self
    }

    /// Sets the note under the table.
    pub(crate) fn note(mut self, t: impl Into<Text>) -> Self {
        self.note = Some(t.into());
        self
    }

    /// Sets the anchor id.
    pub(crate) fn id(mut self, id: impl Into<String>) -> Self {
        self.id = Some(id.into());
        self
    }

    /// Sets a label in place of the automatic number.
    pub(crate) fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }
}

/// Kind of a note box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NoteKind {
    /// Background information (blue).
    Info,
    /// Something the reader must weigh (amber): an assumption broken, a setting guessed.
    Warning,
    /// A failed check (red).
    Danger,
}

/// One element of a report.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Block {
    /// A section heading, level 2 (numbered `1`, `2`, ...) or 3 (numbered `1.1`, ...); `id` is
    /// the anchor.
    Heading {
        /// 2 or 3 (others are clamped).
        level: u8,
        /// Heading text.
        text: String,
        /// Anchor id (unique in the report).
        id: String,
    },
    /// A paragraph.
    Paragraph(Text),
    /// A bulleted list.
    List(Vec<Text>),
    /// A definition list (term, description): settings, symbols.
    Definitions(Vec<(Text, Text)>),
    /// A table.
    Table(Table),
    /// A figure: SVG from [`Figure::to_svg`], a caption after the automatic `Figure N.`, and the
    /// renderer's notes (shown under the caption).
    Figure {
        /// The rendered figure.
        svg: Svg,
        /// Caption.
        caption: Text,
        /// Anchor id.
        id: Option<String>,
    },
    /// A boxed note.
    Note {
        /// Colour and meaning.
        kind: NoteKind,
        /// Bold first line.
        title: String,
        /// Paragraphs.
        body: Vec<Text>,
    },
    /// Preformatted text (a command line, a file excerpt).
    Pre(String),
}

/// A self-contained HTML report.
#[derive(Clone, Debug, PartialEq, Default)]
pub(crate) struct Report {
    /// Document title (`<title>` and the `<h1>`).
    pub title: String,
    /// A line under the title.
    pub subtitle: Option<Text>,
    /// Content.
    pub blocks: Vec<Block>,
    /// Small print at the end (tool version, date, command).
    pub footer: Option<Text>,
    /// Show a table of contents of the level-2 sections.
    pub toc: bool,
}

impl Report {
    /// An empty report with a table of contents.
    pub(crate) fn new(title: impl Into<String>) -> Self {
        Report { title: title.into(), toc: true, ..Report::default() }
    }

    /// Sets the subtitle.
    pub(crate) fn subtitle(&mut self, t: impl Into<Text>) -> &mut Self {
        self.subtitle = Some(t.into());
        self
    }

    /// Sets the footer.
    pub(crate) fn footer(&mut self, t: impl Into<Text>) -> &mut Self {
        self.footer = Some(t.into());
        self
    }

    /// Starts a numbered section; returns its anchor id.
    pub(crate) fn section(&mut self, title: &str) -> String {
        self.heading(2, title)
    }

    /// Starts a numbered subsection; returns its anchor id.
    pub(crate) fn subsection(&mut self, title: &str) -> String {
        self.heading(3, title)
    }

    fn heading(&mut self, level: u8, title: &str) -> String {
        let base = slug(title);
        let mut id = base.clone();
        let mut k = 2;
        while self.ids().any(|i| i == id) {
            id = format!("{base}-{k}");
            k += 1;
        }
        self.blocks.push(Block::Heading { level, text: title.to_string(), id: id.clone() });
        id
    }

    fn ids(&self) -> impl Iterator<Item = &str> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Heading { id, .. } => Some(id.as_str()),
            Block::Table(t) => t.id.as_deref(),
            Block::Figure { id, .. } => id.as_deref(),
            _ => None,
        })
    }

    /// Adds a paragraph.
    pub(crate) fn para(&mut self, t: impl Into<Text>) -> &mut Self {
        self.blocks.push(Block::Paragraph(t.into()));
        self
    }

    /// Adds a bulleted list.
    pub(crate) fn list<T: Into<Text>>(&mut self, items: impl IntoIterator<Item = T>) -> &mut Self {
        self.blocks.push(Block::List(items.into_iter().map(Into::into).collect()));
        self
    }

    /// Adds a definition list.
    pub(crate) fn definitions<A: Into<Text>, B: Into<Text>>(
        &mut self,
        items: impl IntoIterator<Item = (A, B)>,
    ) -> &mut Self {
        self.blocks.push(Block::Definitions(items.into_iter().map(|(a, b)| (a.into(), b.into())).collect()));
        self
    }

    /// Adds a table.
    pub(crate) fn table(&mut self, t: Table) -> &mut Self {
        self.blocks.push(Block::Table(t));
        self
    }

    /// Adds a rendered figure.
    pub(crate) fn figure_svg(&mut self, svg: Svg, caption: impl Into<Text>, id: Option<&str>) -> &mut Self {
        self.blocks.push(Block::Figure { svg, caption: caption.into(), id: id.map(str::to_string) });
        self
    }

    /// Renders and adds a figure.
    pub(crate) fn figure(
        &mut self,
        fig: &Figure,
        caption: impl Into<Text>,
        id: Option<&str>,
    ) -> Result<&mut Self> {
        let svg = fig.to_svg()?;
        Ok(self.figure_svg(svg, caption, id))
    }

    /// Adds a note box.
    pub(crate) fn note(&mut self, kind: NoteKind, title: impl Into<String>, body: Vec<Text>) -> &mut Self {
        self.blocks.push(Block::Note { kind, title: title.into(), body });
        self
    }

    /// Adds preformatted text.
    pub(crate) fn pre(&mut self, s: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Pre(s.into()));
        self
    }

    /// The whole document.
    pub(crate) fn to_html(&self) -> String {
        let mut o = String::with_capacity(64 * 1024);
        o.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        o.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        let _ = writeln!(o, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(o, "<style>\n{CSS}</style>\n</head>\n<body>");
        let _ = writeln!(o, "<header>\n<h1>{}</h1>", escape(&self.title));
        if let Some(s) = &self.subtitle {
            o.push_str("<p class=\"subtitle\">");
            s.render(&mut o);
            o.push_str("</p>\n");
        }
        o.push_str("</header>\n");

        // Section numbers.
        let mut numbers = Vec::new();
        let (mut h2, mut h3) = (0, 0);
        for b in &self.blocks {
            if let Block::Heading { level, .. } = b {
                if *level <= 2 {
                    h2 += 1;
                    h3 = 0;
                    numbers.push(format!("{h2}"));
                } else {
                    h3 += 1;
                    numbers.push(format!("{h2}.{h3}"));
                }
            }
        }
        if self.toc {
            let entries: Vec<_> = self
                .blocks
                .iter()
                .filter_map(|b| match b {
                    Block::Heading { level, text, id } => Some((*level, text, id)),
                    _ => None,
                })
                .zip(&numbers)
                .filter(|((level, _, _), _)| *level <= 2)
                .collect();
            if entries.len() > 1 {
                o.push_str("<nav class=\"toc\" aria-label=\"Contents\">\n<p class=\"toc-title\">Contents</p>\n<ol>\n");
                for ((_, text, id), _) in entries {
                    let _ = writeln!(o, "<li><a href=\"#{}\">{}</a></li>", escape(id), escape(text));
                }
                o.push_str("</ol>\n</nav>\n");
            }
        }

        o.push_str("<main>\n");
        let (mut heading_k, mut fig_n, mut tab_n, mut table_k) = (0, 0, 0, 0);
        for b in &self.blocks {
            match b {
                Block::Heading { level, text, id } => {
                    let l = (*level).clamp(2, 3);
                    let _ = writeln!(
                        o,
                        "<h{l} id=\"{}\"><span class=\"secno\">{}</span> {}</h{l}>",
                        escape(id),
                        numbers[heading_k],
                        escape(text)
                    );
                    heading_k += 1;
                }
                Block::Paragraph(t) => {
                    o.push_str("<p>");
                    t.render(&mut o);
                    o.push_str("</p>\n");
                }
                Block::List(items) => {
                    o.push_str("<ul>\n");
                    for t in items {
                        o.push_str("<li>");
                        t.render(&mut o);
                        o.push_str("</li>\n");
                    }
                    o.push_str("</ul>\n");
                }
                Block::Definitions(items) => {
                    o.push_str("<dl class=\"settings\">\n");
                    for (a, d) in items {
                        o.push_str("<dt>");
                        a.render(&mut o);
                        o.push_str("</dt><dd>");
                        d.render(&mut o);
                        o.push_str("</dd>\n");
                    }
                    o.push_str("</dl>\n");
                }
                Block::Table(t) => {
                    let label = match &t.label {
                        Some(l) => l.clone(),
                        None => {
                            tab_n += 1;
                            format!("Table {tab_n}.")
                        }
                    };
                    table_k += 1;
                    render_table(&mut o, t, &label, table_k);
                }
                Block::Figure { svg, caption, id } => {
                    fig_n += 1;
                    o.push_str("<figure");
                    if let Some(id) = id {
                        let _ = write!(o, " id=\"{}\"", escape(id));
                    }
                    o.push_str(">\n");
                    let label = format!("Figure {fig_n}. {}", caption.to_plain());
                    o.push_str(&label_svg(&svg.markup, &label));
                    let _ = write!(o, "\n<figcaption><span class=\"label\">Figure {fig_n}.</span> ");
                    caption.render(&mut o);
                    if !svg.notes.is_empty() {
                        o.push_str("<span class=\"fig-notes\">");
                        for n in &svg.notes {
                            let _ = write!(o, " Plot note: {}.", escape(n));
                        }
                        o.push_str("</span>");
                    }
                    o.push_str("</figcaption>\n</figure>\n");
                }
                Block::Note { kind, title, body } => {
                    let (class, role) = match kind {
                        NoteKind::Info => ("info", "note"),
                        NoteKind::Warning => ("warning", "note"),
                        NoteKind::Danger => ("danger", "alert"),
                    };
                    let _ = writeln!(o, "<aside class=\"note {class}\" role=\"{role}\">");
                    if !title.is_empty() {
                        let _ = writeln!(o, "<p class=\"note-title\">{}</p>", escape(title));
                    }
                    for t in body {
                        o.push_str("<p>");
                        t.render(&mut o);
                        o.push_str("</p>\n");
                    }
                    o.push_str("</aside>\n");
                }
                Block::Pre(s) => {
                    let _ = writeln!(o, "<pre>{}</pre>", escape(s));
                }
            }
        }
        o.push_str("</main>\n");
        if let Some(f) = &self.footer {
            o.push_str("<footer><p>");
            f.render(&mut o);
            o.push_str("</p></footer>\n");
        }
        o.push_str("</body>\n</html>\n");
        o
    }

    /// Writes the document to `path` atomically (see [`crate::io::write_atomic`]).
    pub(crate) fn write(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_html().as_bytes())
    }
}

impl Table {
    /// The table as plain text for a terminal: the caption, the header rows (grouped headings
    /// centred over the columns they span), a rule, the body (numbers right-aligned), and the
    /// note. Marks and tooltips are dropped.
    pub(crate) fn to_text(&self) -> String {
        // Lay the cells out on a grid, honouring row and column spans.
        let rows: Vec<&Vec<Cell>> = self.head.iter().chain(&self.rows).collect();
        let mut occupied: Vec<Vec<bool>> = vec![Vec::new(); rows.len()];
        let mut placed: Vec<(usize, usize, &Cell)> = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            let mut c = 0;
            for cell in row.iter() {
                while occupied[r].get(c).copied().unwrap_or(false) {
                    c += 1;
                }
                let (cs, rs) = (cell.colspan.max(1) as usize, cell.rowspan.max(1) as usize);
                let below = (r + rs).min(rows.len());
                for occ in &mut occupied[r..below] {
                    if occ.len() < c + cs {
                        occ.resize(c + cs, false);
                    }
                    for slot in &mut occ[c..c + cs] {
                        *slot = true;
                    }
                }
                placed.push((r, c, cell));
                c += cs;
            }
        }
        let ncols = occupied.iter().map(Vec::len).max().unwrap_or(0);
        const GAP: usize = 2;
        let width = |cell: &Cell| cell.text.to_plain().chars().count();
        let mut w = vec![0usize; ncols];
        for &(_, c, cell) in placed.iter().filter(|p| p.2.colspan <= 1) {
            w[c] = w[c].max(width(cell));
        }
        for &(_, c, cell) in placed.iter().filter(|p| p.2.colspan > 1) {
            let cs = cell.colspan as usize;
            let have: usize = w[c..c + cs].iter().sum::<usize>() + GAP * (cs - 1);
            if width(cell) > have {
                w[c + cs - 1] += width(cell) - have;
            }
        }
        let total: usize = w.iter().sum::<usize>() + GAP * ncols.saturating_sub(1);
        let mut lines: Vec<String> = Vec::new();
        let wrap_at = total.max(72);
        let caption = match &self.label {
            Some(l) => format!("{l} {}", self.caption.to_plain()),
            None => self.caption.to_plain(),
        };
        let cap = wrap(&caption, wrap_at);
        for r in 0..rows.len() {
            let mut line: Vec<char> = vec![' '; total];
            for &(_, c, cell) in placed.iter().filter(|p| p.0 == r) {
                let cs = cell.colspan.max(1) as usize;
                let start: usize = w[..c].iter().sum::<usize>() + GAP * c;
                let span: usize = w[c..c + cs].iter().sum::<usize>() + GAP * (cs - 1);
                let text: Vec<char> = cell.text.to_plain().chars().collect();
                let pad = span.saturating_sub(text.len());
                let offset = if cs > 1 && r < self.head.len() {
                    pad / 2
                } else if cell.numeric {
                    pad
                } else {
                    0
                };
                for (k, ch) in text.into_iter().enumerate() {
                    if let Some(slot) = line.get_mut(start + offset + k) {
                        *slot = ch;
                    }
                }
            }
            lines.push(line.into_iter().collect::<String>().trim_end().to_string());
            if r + 1 == self.head.len() {
                lines.push("-".repeat(total));
            }
        }
        let mut out = cap;
        for l in lines {
            out.push_str(&l);
            out.push('\n');
        }
        if let Some(n) = &self.note {
            out.push_str(&wrap(&n.to_plain(), wrap_at));
        }
        out
    }
}

/// Word-wraps `s` to lines of at most `width` characters (longer words stand alone), each
/// ending in a newline; empty for empty input.
fn wrap(s: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in s.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// A table: the caption as a paragraph above it (a `<caption>` would be as narrow as a narrow
/// table), tied to the table by `aria-labelledby`.
fn render_table(o: &mut String, t: &Table, label: &str, seq: usize) {
    let cap_id = match &t.id {
        Some(id) => format!("{id}-caption"),
        None => format!("table-caption-{seq}"),
    };
    let _ = write!(
        o,
        "<div class=\"table-wrap\">\n<p class=\"caption\" id=\"{}\"><span class=\"label\">{}</span> ",
        escape(&cap_id),
        escape(label)
    );
    t.caption.render(o);
    o.push_str("</p>\n<div class=\"table-scroll\">\n<table");
    if let Some(id) = &t.id {
        let _ = write!(o, " id=\"{}\"", escape(id));
    }
    let _ = writeln!(o, " aria-labelledby=\"{}\">", escape(&cap_id));
    if !t.head.is_empty() {
        o.push_str("<thead>\n");
        for row in &t.head {
            o.push_str("<tr>");
            for c in row {
                c.render(o, true);
            }
            o.push_str("</tr>\n");
        }
        o.push_str("</thead>\n");
    }
    o.push_str("<tbody>\n");
    for row in &t.rows {
        o.push_str("<tr>");
        for c in row {
            c.render(o, false);
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</tbody>\n</table>\n</div>\n");
    if let Some(note) = &t.note {
        o.push_str("<p class=\"table-note\">");
        note.render(o);
        o.push_str("</p>\n");
    }
    o.push_str("</div>\n");
}

/// Adds `role="img"` and an accessible label to the opening `<svg` tag.
fn label_svg(markup: &str, label: &str) -> String {
    match markup.find("<svg") {
        Some(i) => {
            let mut s = String::with_capacity(markup.len() + label.len() + 32);
            s.push_str(&markup[..i + 4]);
            let _ = write!(s, " role=\"img\" aria-label=\"{}\"", escape(label));
            s.push_str(&markup[i + 4..]);
            s
        }
        None => markup.to_string(),
    }
}

/// An anchor id from a heading: lower-case ASCII letters and digits, dashes between words.
fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.is_empty() && !out.ends_with('-') {
            out.push('-');
        }
    }
    let out = out.trim_end_matches('-').to_string();
    if out.is_empty() { "section".to_string() } else { out }
}

const CSS: &str = r#":root { --fg: #1b1b1f; --muted: #5b5e66; --rule: #d5d8de; --accent: #0b5cad; }
html { font-size: 17px; }
body { max-width: 58rem; margin: 2.2rem auto 3rem; padding: 0 1.4rem; color: var(--fg); background: #fff;
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Noto Sans", "Liberation Sans", "DejaVu Sans", Arial, sans-serif;
  line-height: 1.55; }
h1 { font-size: 1.95rem; line-height: 1.2; margin: 0 0 .3rem; }
.subtitle { color: var(--muted); margin: 0 0 1.2rem; }
h2 { font-size: 1.4rem; margin: 2.4rem 0 .8rem; padding-bottom: .25rem; border-bottom: 1px solid var(--rule); }
h3 { font-size: 1.14rem; margin: 1.8rem 0 .6rem; }
.secno { color: var(--muted); margin-right: .35rem; }
p, ul, dl { margin: .6rem 0; }
li { margin: .2rem 0; }
a { color: var(--accent); }
code { font-family: ui-monospace, "SFMono-Regular", "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: .88em;
  background: #f2f3f5; padding: .05em .3em; border-radius: 3px; }
pre { font-family: ui-monospace, "SFMono-Regular", "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: .85rem;
  background: #f5f6f8; border: 1px solid #e4e6ea; padding: .7rem .9rem; overflow-x: auto; border-radius: 4px; }
nav.toc { background: #f7f8fa; border: 1px solid #e4e6ea; border-radius: 4px; padding: .5rem 1.2rem .6rem; margin: 1rem 0 1.5rem; }
nav.toc .toc-title { font-weight: 600; margin: .2rem 0; }
nav.toc ol { margin: .2rem 0; padding-left: 1.4rem; }
.table-wrap { margin: 1.3rem 0; }
.table-scroll { overflow-x: auto; }
table { border-collapse: collapse; font-size: .94rem; }
p.caption { margin: 0 0 .45rem; font-size: .95rem; }
.caption .label, figcaption .label { font-weight: 700; }
th, td { padding: .32rem .6rem; border-bottom: 1px solid #e3e5e9; vertical-align: top; }
thead th { background: #f3f5f8; border-bottom: 1px solid #b9bec7; text-align: center; font-weight: 600; }
thead th.num { text-align: right; }
thead tr:first-child th { border-top: 2px solid #6b7280; }
tbody tr:last-child th, tbody tr:last-child td { border-bottom: 2px solid #6b7280; }
tbody th { text-align: left; font-weight: 600; white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td a { white-space: nowrap; }
.good { color: #0b6e31; }
.bad { color: #b1231b; font-weight: 600; }
.muted { color: var(--muted); }
.strong { font-weight: 700; }
.table-note { font-size: .86rem; color: var(--muted); margin: .45rem 0 0; max-width: 52rem; }
figure { margin: 1.6rem 0; }
figure svg { display: block; width: 100%; height: auto; border: 1px solid #eceef1; }
figcaption { font-size: .92rem; color: #33363d; margin-top: .5rem; }
.fig-notes { color: #8a4b00; }
dl.settings { display: grid; grid-template-columns: minmax(9rem, max-content) 1fr; gap: .3rem 1.4rem; }
dl.settings dt { font-weight: 600; }
dl.settings dd { margin: 0; }
aside.note { border-left: 4px solid; padding: .55rem 1rem; margin: 1.1rem 0; border-radius: 0 4px 4px 0; }
aside.note p { margin: .3rem 0; }
aside.note .note-title { font-weight: 700; }
aside.note.info { border-color: #2f6db5; background: #eef4fb; }
aside.note.warning { border-color: #c47a00; background: #fff5e0; }
aside.note.danger { border-color: #b1231b; background: #fdecea; }
footer { margin-top: 3rem; padding-top: .6rem; border-top: 1px solid var(--rule); color: var(--muted); font-size: .85rem; }
@page { size: A4; margin: 16mm 15mm; }
@media print {
  html { font-size: 10pt; }
  body { max-width: none; margin: 0; padding: 0; }
  nav.toc { display: none; }
  h2, h3 { break-after: avoid; }
  figure, .table-wrap, aside.note, dl.settings { break-inside: avoid; }
  figure svg { border: none; }
  a { color: inherit; text-decoration: none; }
  aside.note, thead th { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backticks_are_code() {
        let t = Text::parse("gain `K_1` of eq 48 and `x<y`");
        let mut s = String::new();
        t.render(&mut s);
        assert_eq!(s, "gain <code>K_1</code> of eq 48 and <code>x&lt;y</code>");
        assert_eq!(Text::parse("a ` b").to_plain(), "a ` b");
    }

    #[test]
    fn slugs_are_unique() {
        let mut r = Report::new("t");
        assert_eq!(r.section("Design & certificate"), "design-certificate");
        assert_eq!(r.section("Design & certificate"), "design-certificate-2");
        assert_eq!(r.section("±"), "section");
    }
}
