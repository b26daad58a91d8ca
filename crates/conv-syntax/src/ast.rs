//! The syntax tree. Every node keeps the byte span of its text so that every
//! later diagnostic can point at exactly what the user wrote.

use crate::span::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Use(UseDecl),
    Let(LetDecl),
    Template(TemplateDecl),
    Probe(ProbeDecl),
    Block(Block),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Use(u) => u.span,
            Item::Let(l) => l.span,
            Item::Template(t) => t.span,
            Item::Probe(p) => p.span,
            Item::Block(b) => b.span,
        }
    }
}

/// Where an import comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum UseSource {
    /// `use std::motors::ie3_300kw` - a path of identifiers (first segment `std`
    /// for the shipped library).
    Module(Vec<Ident>),
    /// `use "site.conv"` or `use "site.conv"::name` - a file relative to the importer.
    File {
        path: String,
        path_span: Span,
        name: Option<Ident>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct UseDecl {
    pub source: UseSource,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LetDecl {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct TemplateDecl {
    pub name: Ident,
    pub block: Block,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ProbeDecl {
    pub name: Ident,
    pub target: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LabelKind {
    Ident(String),
    Str(String),
    Int(u64),
}

#[derive(Clone, Debug, PartialEq)]
pub struct BlockLabel {
    pub kind: LabelKind,
    pub span: Span,
}

impl BlockLabel {
    /// The label as text, whatever its form.
    pub fn text(&self) -> String {
        match &self.kind {
            LabelKind::Ident(s) | LabelKind::Str(s) => s.clone(),
            LabelKind::Int(n) => n.to_string(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub kind: Ident,
    pub labels: Vec<BlockLabel>,
    /// `from TEMPLATE`: the block starts from a template's fields.
    pub from: Option<Ident>,
    pub entries: Vec<Entry>,
    pub span: Span,
    /// From the kind to the opening brace: where "this block" diagnostics point.
    pub header_span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    Field(Field),
    Block(Block),
    Assert(Assertion),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub name: Ident,
    pub value: Expr,
    /// `per loop`, `per unit`, `per metre`.
    pub per: Option<Ident>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compare {
    Le,
    Ge,
    Lt,
    Gt,
    Eq,
}

impl Compare {
    pub fn symbol(self) -> &'static str {
        match self {
            Compare::Le => "<=",
            Compare::Ge => ">=",
            Compare::Lt => "<",
            Compare::Gt => ">",
            Compare::Eq => "==",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Assertion {
    pub lhs: Expr,
    pub compare: Compare,
    pub compare_span: Span,
    pub rhs: Expr,
    pub tolerance: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct UnitText {
    pub text: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PathSeg {
    Member(Ident),
    Index(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number as written, with its unit text if any (`4456.67 N*m`).
    Number {
        value: f64,
        text: String,
        unit: Option<UnitText>,
    },
    Str(String),
    /// `n_rated`, `head.motor.rated_speed`, `carry.unit[10]`.
    Path {
        root: Ident,
        rest: Vec<PathSeg>,
    },
    Call {
        func: Ident,
        args: Vec<Expr>,
    },
    List(Vec<Expr>),
    Neg(Box<Expr>),
    Binary {
        op: BinOp,
        op_span: Span,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `( expr )`, kept so the formatter can reproduce the user's grouping.
    Paren(Box<Expr>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

impl Expr {
    /// The expression with parentheses peeled off.
    pub fn peeled(&self) -> &Expr {
        match &self.kind {
            ExprKind::Paren(inner) => inner.peeled(),
            _ => self,
        }
    }

    /// `a.b.c` as a list of names, if the expression is a plain dotted path.
    pub fn dotted(&self) -> Option<Vec<&Ident>> {
        match &self.peeled().kind {
            ExprKind::Path { root, rest } => {
                let mut out = vec![root];
                for seg in rest {
                    match seg {
                        PathSeg::Member(m) => out.push(m),
                        PathSeg::Index(_) => return None,
                    }
                }
                Some(out)
            }
            _ => None,
        }
    }
}
