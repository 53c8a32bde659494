//! The syntax tree: what the parser produces, spanned and still generic.
//!
//! Invariants: every node carries the byte span of its text; sums and products are flat lists,
//! so only brackets make the tree deep.

use crate::diag::Span;

/// A name with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The text.
    pub text: String,
    /// Where it was written.
    pub span: Span,
}

/// A whole file: `kind "name" { items }`.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// `chain` or `manipulator` (checked by the lowering).
    pub kind: Ident,
    /// The quoted name without its quotes.
    pub name: String,
    /// Span of the quoted name.
    pub name_span: Span,
    /// The items of the top-level block.
    pub items: Vec<Item>,
}

/// One entry of a block.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `let name = expr;`
    Let(Binding),
    /// `name = expr;`
    Property(Binding),
    /// `kind word* { items }`
    Block(Block),
}

/// A `let` or a property: a name bound to an expression.
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    /// The bound name.
    pub name: Ident,
    /// The value.
    pub value: Expr,
    /// The `± width` written after the value, if any.
    pub uncertainty: Option<Uncertainty>,
    /// The whole item, up to and including the `;`.
    pub span: Span,
}

/// `± width` or `± width %` after a value (`+-` is the ASCII spelling).
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// The width: a quantity in the value's unit, or a percentage of the value.
    pub width: Expr,
    /// True for `± width %`, a width relative to the value.
    pub percent: bool,
    /// From the `±` to the end of the width (and its `%`).
    pub span: Span,
}

/// A nested block.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The first word: what kind of block (`joint`, `mass`, `observer`, …).
    pub kind: Ident,
    /// The further header words: names and sub-kinds (`shoulder revolute`).
    pub words: Vec<Ident>,
    /// The items inside the braces.
    pub items: Vec<Item>,
    /// From the kind to the last header word.
    pub header_span: Span,
    /// The whole block.
    pub span: Span,
}

/// An expression with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it was written.
    pub span: Span,
}

/// `+`/`-` between terms, `*`/`/` between factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operator {
    /// `+`
    Add,
    /// `-`
    Subtract,
    /// `*`
    Multiply,
    /// `/`
    Divide,
}

/// The expression forms.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A number literal with an optional unit directly after it (`30 mm`, `0.5`).
    Quantity {
        /// The literal as written.
        number: String,
        /// Span of the literal.
        number_span: Span,
        /// The unit, if any.
        unit: Option<UnitExpr>,
    },
    /// An identifier: a `let` constant, `pi`, or a word such as `kalman` or a mass name.
    Name(String),
    /// `-x`.
    Negate(Box<Expr>),
    /// `first op term op term ...` with `+`/`-`.
    Sum(Box<Expr>, Vec<(Operator, Expr)>),
    /// `first op factor op factor ...` with `*`/`/`.
    Product(Box<Expr>, Vec<(Operator, Expr)>),
    /// `base ^ exponent`.
    Power(Box<Expr>, Box<Expr>),
    /// `[ entries ] unit?`: a list when no entry has `=>`, a table when all have.
    Bracket {
        /// The entries.
        entries: Vec<BracketEntry>,
        /// A unit applying to every (list) element.
        unit: Option<UnitExpr>,
    },
}

/// One entry of a bracket: `value` or `value => result`.
#[derive(Debug, Clone, PartialEq)]
pub struct BracketEntry {
    /// The value (the velocity, for a table row).
    pub value: Expr,
    /// The `=> result` part, for a table row.
    pub result: Option<Expr>,
}

/// A unit: factors joined by `*` and `/` (the first factor's operator is `Multiply`).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitExpr {
    /// Factors in order.
    pub factors: Vec<(Operator, UnitFactor)>,
    /// The whole unit text.
    pub span: Span,
}

/// `name^p`, `(unit)^p` or the `1` of `1/s`.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitFactor {
    /// What is raised.
    pub base: UnitBase,
    /// The integer power (1 when not written).
    pub power: i32,
    /// Where it was written.
    pub span: Span,
}

/// The base of a unit factor.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitBase {
    /// A unit name, possibly prefixed (`mN`, `rpm`).
    Name(String),
    /// A parenthesised unit.
    Group(Box<UnitExpr>),
    /// The `1` of `1/s`.
    One,
}
