//! Constant folding: expressions to values with dimensions. Every problem is
//! reported once, at the smallest span that explains it, and evaluation goes
//! on (a failed sub-expression yields `None` and no further messages).

use crate::codes;
use crate::suggest;
use conv_syntax::ast::{BinOp, Expr, ExprKind, PathSeg};
use conv_syntax::{Diagnostic, FileId, Span};
use conv_units::{describe, parse_unit, Dimension, Quantity, Rational, UnitErrorKind};
use std::collections::HashMap;

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Num(Quantity),
    Str(String),
    List(Vec<(Value, Span)>),
}

impl Value {
    pub fn kind_name(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Str(_) => "a string",
            Value::List(_) => "a list",
        }
    }
}

/// Something a name can stand for in expressions.
#[derive(Clone, Debug)]
pub enum Binding {
    /// A `let` constant: its expression, in the scope of its file.
    Let {
        file: FileId,
        expr: Expr,
        span: Span,
    },
    /// A field of a block, reachable by its dotted path (`head.motor.rated_speed`).
    Field {
        file: FileId,
        expr: Expr,
        span: Span,
    },
    /// A built-in constant.
    Builtin(Quantity),
}

/// Names visible in one file.
#[derive(Default, Debug, Clone)]
pub struct Scope {
    pub names: HashMap<String, Binding>,
}

pub struct Evaluator<'a> {
    pub scopes: &'a HashMap<FileId, Scope>,
    /// Dotted field paths, visible from every file of the compilation.
    pub fields: &'a HashMap<String, Binding>,
    pub diagnostics: Vec<Diagnostic>,
    memo: HashMap<Span, Option<Value>>,
    /// The definitions being evaluated, outermost first, and where each
    /// stands in that list (for cycle detection in constant time).
    in_progress: Vec<(String, Span)>,
    in_progress_at: HashMap<Span, usize>,
    /// The end of the start programme, once known (for `end_of_start`).
    pub end_of_start: Option<f64>,
    /// True while the `simulate` or the `stop` block is evaluated: the only
    /// places where `end_of_start` means something.
    pub in_simulate: bool,
    /// Names that may appear but have no value in this context (reported by the caller).
    pub unit_names: &'a dyn Fn(&str) -> bool,
}

fn q(value: f64, dim: Dimension) -> Value {
    Value::Num(Quantity { value, dim })
}

pub fn builtins() -> Vec<(&'static str, Quantity)> {
    vec![
        (
            "pi",
            Quantity {
                value: std::f64::consts::PI,
                dim: Dimension::NONE,
            },
        ),
        (
            "g_n",
            Quantity {
                value: 9.80665,
                dim: Dimension::LENGTH.div(Dimension::TIME.powi(2)),
            },
        ),
    ]
}

/// How a dimension is named in messages: "torque or energy [N*m]".
pub fn dim_words(d: Dimension) -> String {
    describe(d)
}

impl<'a> Evaluator<'a> {
    pub fn new(
        scopes: &'a HashMap<FileId, Scope>,
        fields: &'a HashMap<String, Binding>,
        unit_names: &'a dyn Fn(&str) -> bool,
    ) -> Self {
        Evaluator {
            scopes,
            fields,
            diagnostics: Vec::new(),
            memo: HashMap::new(),
            in_progress: Vec::new(),
            in_progress_at: HashMap::new(),
            end_of_start: None,
            in_simulate: false,
            unit_names,
        }
    }

    fn err(&mut self, d: Diagnostic) -> Option<Value> {
        self.diagnostics.push(d);
        None
    }

    pub fn eval(&mut self, file: FileId, e: &Expr) -> Option<Value> {
        match &e.kind {
            ExprKind::Number { value, unit, .. } => {
                let Some(unit) = unit else {
                    return Some(q(*value, Dimension::NONE));
                };
                match parse_unit(&unit.text) {
                    Ok(u) => Some(q(value * u.factor, u.dim)),
                    Err(err) => {
                        let span = unit.span.sub_span(err.range.clone());
                        let d = match &err.kind {
                            UnitErrorKind::Unknown(unknown) => {
                                let mut d = Diagnostic::error(codes::UNITS_UNKNOWN, format!("unknown unit `{}`", unknown.name))
                                    .with_primary(span, "not a unit");
                                let scope_has = self.scopes.get(&file).is_some_and(|s| s.names.contains_key(&unknown.name));
                                if scope_has {
                                    d = d.with_help(format!(
                                        "`{}` is a constant, not a unit; multiply with spaces around `*`: `{} * {}`",
                                        unknown.name,
                                        e.span_text_number(),
                                        unknown.name
                                    ));
                                } else if let Some(hint) = &unknown.hint {
                                    d = d.with_help(hint.clone());
                                    if let Some(unit) = &unknown.replacement {
                                        d = d.with_fix(format!("replace with `{unit}`"), span, unit.clone());
                                    }
                                } else if !unknown.suggestions.is_empty() {
                                    d = d.with_help(format!(
                                        "did you mean {}?",
                                        unknown
                                            .suggestions
                                            .iter()
                                            .map(|s| format!("`{s}`"))
                                            .collect::<Vec<_>>()
                                            .join(" or ")
                                    ));
                                    for s in &unknown.suggestions {
                                        d = d.with_fix(format!("replace with `{s}`"), span, s.to_string());
                                    }
                                } else {
                                    d = d.with_help("see docs/language.md#units for the units convc knows");
                                }
                                d
                            }
                            UnitErrorKind::Syntax(msg) => Diagnostic::error(codes::UNITS_SYNTAX, format!("malformed unit `{}`", unit.text))
                                .with_primary(span, msg.clone())
                                .with_help("units are joined with `*` and `/`, powers written `^2` or `^-1`, with no spaces: `N*m*s/rad`, `m/s^2`"),
                        };
                        self.err(d)
                    }
                }
            }
            ExprKind::Str(s) => Some(Value::Str(s.clone())),
            ExprKind::Paren(inner) => self.eval(file, inner),
            ExprKind::List(items) => {
                let mut out = Vec::new();
                let mut ok = true;
                for item in items {
                    match self.eval(file, item) {
                        Some(v) => out.push((v, item.span)),
                        None => ok = false,
                    }
                }
                ok.then_some(Value::List(out))
            }
            ExprKind::Neg(inner) => match self.eval(file, inner)? {
                Value::Num(v) => Some(q(-v.value, v.dim)),
                other => self.not_a_number(inner.span, &other, "negate"),
            },
            ExprKind::Binary {
                op,
                op_span,
                lhs,
                rhs,
            } => {
                let l = self.eval(file, lhs);
                let r = self.eval(file, rhs);
                let (l, r) = (l?, r?);
                let (lv, rv) = match (l, r) {
                    (Value::Num(a), Value::Num(b)) => (a, b),
                    (Value::Num(_), other) => {
                        return self.not_a_number(rhs.span, &other, op.symbol())
                    }
                    (other, _) => return self.not_a_number(lhs.span, &other, op.symbol()),
                };
                self.binary(*op, *op_span, lhs, lv, rhs, rv, e.span)
            }
            ExprKind::Call { func, args } => self.call(file, func, args, e.span),
            ExprKind::Path { root, rest } => self.path(file, root, rest, e.span),
        }
    }

    fn not_a_number(&mut self, span: Span, v: &Value, what: &str) -> Option<Value> {
        self.err(
            Diagnostic::error(
                codes::SCHEMA_WRONG_KIND,
                format!("cannot use {} with `{what}`", v.kind_name()),
            )
            .with_primary(span, format!("this is {}", v.kind_name()))
            .with_help("arithmetic works on numbers with units only"),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn binary(
        &mut self,
        op: BinOp,
        op_span: Span,
        lhs: &Expr,
        l: Quantity,
        rhs: &Expr,
        r: Quantity,
        span: Span,
    ) -> Option<Value> {
        let value = match op {
            BinOp::Add | BinOp::Sub => {
                if l.dim != r.dim {
                    let mut d = Diagnostic::error(
                        codes::UNITS_OPERANDS,
                        format!(
                            "cannot {} {} and {}",
                            if op == BinOp::Add { "add" } else { "subtract" },
                            dim_words(l.dim),
                            dim_words(r.dim)
                        ),
                    )
                    .with_primary(op_span, "the two sides must have the same dimension")
                    .with_secondary(lhs.span, dim_words(l.dim))
                    .with_secondary(rhs.span, dim_words(r.dim));
                    if let Some(hint) = conv_units::mismatch_hint(l.dim, r.dim) {
                        d = d.with_help(hint);
                    }
                    return self.err(d);
                }
                if op == BinOp::Add {
                    q(l.value + r.value, l.dim)
                } else {
                    q(l.value - r.value, l.dim)
                }
            }
            BinOp::Mul => match l.dim.checked_mul(r.dim) {
                Some(dim) => q(l.value * r.value, dim),
                None => return self.exponent_overflow(op_span, lhs, l.dim, rhs, r.dim),
            },
            BinOp::Div => {
                if r.value == 0.0 {
                    return self.err(
                        Diagnostic::error(codes::EXPR_NOT_FINITE, "division by zero")
                            .with_primary(rhs.span, "this is zero")
                            .with_help("check the divisor"),
                    );
                }
                match l.dim.checked_div(r.dim) {
                    Some(dim) => q(l.value / r.value, dim),
                    None => return self.exponent_overflow(op_span, lhs, l.dim, rhs, r.dim),
                }
            }
            BinOp::Pow => {
                if !r.dim.is_dimensionless() {
                    return self.err(
                        Diagnostic::error(
                            codes::EXPR_EXPONENT,
                            format!(
                                "an exponent must be dimensionless, found {}",
                                dim_words(r.dim)
                            ),
                        )
                        .with_primary(rhs.span, "this has a unit")
                        .with_help("write the power as a plain number: `x ^ 2`"),
                    );
                }
                let dim = if l.dim.is_dimensionless() {
                    Dimension::NONE
                } else {
                    let twice = r.value * 2.0;
                    if (twice - twice.round()).abs() > 1e-12 || twice.abs() > 64.0 {
                        return self.err(
                            Diagnostic::error(codes::EXPR_EXPONENT, format!("cannot raise {} to the power {}", dim_words(l.dim), r.value))
                                .with_primary(rhs.span, "a quantity with a unit needs a whole or half power")
                                .with_secondary(lhs.span, dim_words(l.dim))
                                .with_help("only whole and half powers keep units meaningful (`^2`, `^0.5`, `sqrt(x)`)"),
                        );
                    }
                    match l.dim.checked_powr(Rational::new(twice.round() as i32, 2)) {
                        Some(d) => d,
                        None => {
                            return self.err(
                                Diagnostic::error(
                                    codes::EXPR_EXPONENT,
                                    "exponent too large for the unit",
                                )
                                .with_primary(rhs.span, "too large")
                                .with_help("use a smaller power"),
                            )
                        }
                    }
                };
                q(l.value.powf(r.value), dim)
            }
        };
        self.finite(value, span)
    }

    /// A product or quotient whose unit exponents overflow: an error on the
    /// expression, never a panic.
    fn exponent_overflow(
        &mut self,
        op_span: Span,
        lhs: &Expr,
        l: Dimension,
        rhs: &Expr,
        r: Dimension,
    ) -> Option<Value> {
        self.err(
            Diagnostic::error(
                codes::EXPR_EXPONENT,
                "the unit of this product or quotient has an exponent too large to hold",
            )
            .with_primary(op_span, "the exponents overflow here")
            .with_secondary(lhs.span, dim_words(l))
            .with_secondary(rhs.span, dim_words(r))
            .with_help("no physical quantity has such a unit; check the powers that built it"),
        )
    }

    fn finite(&mut self, v: Value, span: Span) -> Option<Value> {
        if let Value::Num(quantity) = &v {
            if !quantity.value.is_finite() {
                return self.err(
                    Diagnostic::error(codes::EXPR_NOT_FINITE, "the value is not a finite number")
                        .with_primary(span, "this overflows or is undefined")
                        .with_help("check for very large powers, logarithms of zero or square roots of negative values"),
                );
            }
        }
        Some(v)
    }

    fn call(
        &mut self,
        file: FileId,
        func: &conv_syntax::ast::Ident,
        args: &[Expr],
        span: Span,
    ) -> Option<Value> {
        const FUNCS: &[&str] = &[
            "sqrt", "exp", "ln", "sin", "cos", "tan", "abs", "min", "max",
        ];
        if !FUNCS.contains(&func.name.as_str()) {
            let help = if crate::schema::AGGREGATES.contains(&func.name.as_str()) {
                format!("`{}(...)` of a recorded signal is only allowed on the left of an expectation in `expect`", func.name)
            } else {
                suggest::help_for(&func.name, FUNCS, "function")
            };
            return self.err(
                Diagnostic::error(
                    codes::EXPR_FUNCTION,
                    format!("unknown function `{}`", func.name),
                )
                .with_primary(func.span, "not a function")
                .with_help(help),
            );
        }
        let mut values = Vec::new();
        for a in args {
            match self.eval(file, a)? {
                Value::Num(v) => values.push((v, a.span)),
                other => return self.not_a_number(a.span, &other, &func.name),
            }
        }
        let variadic = matches!(func.name.as_str(), "min" | "max");
        if (variadic && values.is_empty()) || (!variadic && values.len() != 1) {
            return self.err(
                Diagnostic::error(
                    codes::EXPR_FUNCTION,
                    format!(
                        "`{}` takes {}, found {}",
                        func.name,
                        if variadic {
                            "one or more arguments"
                        } else {
                            "one argument"
                        },
                        values.len()
                    ),
                )
                .with_primary(span, "wrong number of arguments")
                .with_help(format!("write `{}(x)`", func.name)),
            );
        }
        let (x, xspan) = values[0];
        let need_plain = |ev: &mut Self, allow_angle: bool| -> bool {
            let ok = x.dim.is_dimensionless() || (allow_angle && x.dim == Dimension::ANGLE);
            if !ok {
                ev.diagnostics.push(
                    Diagnostic::error(
                        codes::EXPR_FUNCTION,
                        format!(
                            "`{}` needs a dimensionless argument{}, found {}",
                            func.name,
                            if allow_angle { " or an angle" } else { "" },
                            dim_words(x.dim)
                        ),
                    )
                    .with_primary(xspan, dim_words(x.dim))
                    .with_help("divide by a reference value to make the argument dimensionless"),
                );
            }
            ok
        };
        let value = match func.name.as_str() {
            "sqrt" => {
                if x.value < 0.0 {
                    return self.err(
                        Diagnostic::error(
                            codes::EXPR_NOT_FINITE,
                            "square root of a negative value",
                        )
                        .with_primary(xspan, "negative")
                        .with_help("check the sign of the argument"),
                    );
                }
                match x.dim.checked_powr(Rational::new(1, 2)) {
                    Some(dim) => q(x.value.sqrt(), dim),
                    None => return self.err(
                        Diagnostic::error(
                            codes::EXPR_EXPONENT,
                            "the square root's unit has an exponent too large to hold",
                        )
                        .with_primary(xspan, dim_words(x.dim))
                        .with_help(
                            "no physical quantity has such a unit; check the powers that built it",
                        ),
                    ),
                }
            }
            "exp" => {
                if !need_plain(self, false) {
                    return None;
                }
                q(x.value.exp(), Dimension::NONE)
            }
            "ln" => {
                if !need_plain(self, false) {
                    return None;
                }
                if x.value <= 0.0 {
                    return self.err(
                        Diagnostic::error(
                            codes::EXPR_NOT_FINITE,
                            "logarithm of a value that is not positive",
                        )
                        .with_primary(xspan, "not positive")
                        .with_help("ln is defined for positive values only"),
                    );
                }
                q(x.value.ln(), Dimension::NONE)
            }
            "sin" | "cos" | "tan" => {
                if !need_plain(self, true) {
                    return None;
                }
                let v = match func.name.as_str() {
                    "sin" => x.value.sin(),
                    "cos" => x.value.cos(),
                    _ => x.value.tan(),
                };
                q(v, Dimension::NONE)
            }
            "abs" => q(x.value.abs(), x.dim),
            _ => {
                for (v, s) in &values[1..] {
                    if v.dim != x.dim {
                        return self.err(
                            Diagnostic::error(
                                codes::UNITS_OPERANDS,
                                format!("`{}` needs arguments of one dimension", func.name),
                            )
                            .with_primary(*s, dim_words(v.dim))
                            .with_secondary(xspan, dim_words(x.dim))
                            .with_help("give every argument the same dimension"),
                        );
                    }
                }
                let pick = values.iter().map(|(v, _)| v.value);
                let v = if func.name == "min" {
                    pick.fold(f64::INFINITY, f64::min)
                } else {
                    pick.fold(f64::NEG_INFINITY, f64::max)
                };
                q(v, x.dim)
            }
        };
        self.finite(value, span)
    }

    fn path(
        &mut self,
        file: FileId,
        root: &conv_syntax::ast::Ident,
        rest: &[PathSeg],
        span: Span,
    ) -> Option<Value> {
        if root.name == "end_of_start" && rest.is_empty() {
            if !self.in_simulate {
                return self.err(
                    Diagnostic::error(codes::NAME_UNKNOWN, "`end_of_start` is only defined inside `simulate` and `stop`")
                        .with_primary(span, "not known here")
                        .with_help("use it in `simulate { until = end_of_start + 5 s }` or `stop coast { at = end_of_start + 10 s }`; elsewhere write the time itself"),
                );
            }
            // `None`: the programme could not be computed, which was
            // reported where it failed.
            return self.end_of_start.map(|t| q(t, Dimension::TIME));
        }
        let mut dotted = root.name.clone();
        for seg in rest {
            match seg {
                PathSeg::Member(m) => {
                    dotted.push('.');
                    dotted.push_str(&m.name);
                }
                PathSeg::Index(_) => {
                    return self.err(
                        Diagnostic::error(codes::SCHEMA_WRONG_KIND, "a belt position is not a value")
                            .with_primary(span, "this names a belt unit")
                            .with_help("belt units are named in `probe` declarations; refer to the probe in `expect`"),
                    );
                }
            }
        }
        let Some(binding) = self.resolve(file, root, rest, &dotted) else {
            let mut candidates: Vec<&str> = self
                .scopes
                .get(&file)
                .map(|s| s.names.keys().map(String::as_str).collect())
                .unwrap_or_default();
            candidates.extend(self.fields.keys().map(String::as_str));
            let mut d = Diagnostic::error(codes::NAME_UNKNOWN, format!("unknown name `{dotted}`"))
                .with_primary(span, "not defined");
            d = match suggest::closest(&dotted, candidates.iter().copied()) {
                Some(c) => d.with_help(format!("did you mean `{c}`?")).with_fix(
                    format!("replace with `{c}`"),
                    span,
                    c,
                ),
                None if (self.unit_names)(&dotted) => d.with_help(format!(
                    "`{dotted}` is a unit; write it after a number: `1 {dotted}`"
                )),
                None if dotted == "end_of_start" => {
                    d.with_help("`end_of_start` is only defined inside `simulate` and `stop`")
                }
                None => d.with_help("define it with `let`, or import it with `use`"),
            };
            return self.err(d);
        };
        match binding {
            Binding::Builtin(v) => Some(Value::Num(v)),
            Binding::Let {
                file: f,
                expr,
                span: def,
            }
            | Binding::Field {
                file: f,
                expr,
                span: def,
            } => self.eval_def(&dotted, f, &expr, def, span),
        }
    }

    /// What a name stands for: a constant of the file's scope, else a field
    /// by its dotted path. The one lookup for evaluation and for ordering.
    fn resolve(
        &self,
        file: FileId,
        root: &conv_syntax::ast::Ident,
        rest: &[PathSeg],
        dotted: &str,
    ) -> Option<Binding> {
        if rest.is_empty() {
            self.scopes
                .get(&file)
                .and_then(|s| s.names.get(&root.name))
                .cloned()
        } else {
            None
        }
        .or_else(|| self.fields.get(dotted).cloned())
    }

    /// The definitions `expr` refers to and that are not evaluated yet, in
    /// the order they appear. The walk uses its own stack.
    fn pending_dependencies(&self, file: FileId, expr: &Expr) -> Vec<Pending> {
        let mut out = Vec::new();
        let mut todo = vec![expr];
        while let Some(e) = todo.pop() {
            match &e.kind {
                ExprKind::Number { .. } | ExprKind::Str(_) => {}
                ExprKind::Paren(inner) | ExprKind::Neg(inner) => todo.push(inner),
                ExprKind::List(items) | ExprKind::Call { args: items, .. } => {
                    todo.extend(items.iter().rev())
                }
                ExprKind::Binary { lhs, rhs, .. } => {
                    todo.push(rhs);
                    todo.push(lhs);
                }
                ExprKind::Path { root, rest } => {
                    if rest.iter().any(|s| matches!(s, PathSeg::Index(_)))
                        || (root.name == "end_of_start" && rest.is_empty())
                    {
                        continue;
                    }
                    let mut dotted = root.name.clone();
                    for seg in rest {
                        if let PathSeg::Member(m) = seg {
                            dotted.push('.');
                            dotted.push_str(&m.name);
                        }
                    }
                    if let Some(
                        Binding::Let {
                            file: f,
                            expr,
                            span: def,
                        }
                        | Binding::Field {
                            file: f,
                            expr,
                            span: def,
                        },
                    ) = self.resolve(file, root, rest, &dotted)
                    {
                        if !self.memo.contains_key(&def) && !self.in_progress_at.contains_key(&def)
                        {
                            out.push(Pending {
                                name: dotted,
                                file: f,
                                expr,
                                def,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    fn enter(&mut self, name: &str, def: Span) {
        self.in_progress_at.insert(def, self.in_progress.len());
        self.in_progress.push((name.to_string(), def));
    }

    fn leave(&mut self) {
        if let Some((_, def)) = self.in_progress.pop() {
            self.in_progress_at.remove(&def);
        }
    }

    /// Evaluates, deepest first and with an explicit stack, every definition
    /// `expr` depends on, so that evaluating `expr` itself finds them
    /// memoised and never nests one definition's evaluation inside another's:
    /// a chain of 3,000 constants costs no native stack. Cycles are left for
    /// the evaluation to find, where the chain is known.
    fn evaluate_dependencies_first(&mut self, file: FileId, expr: &Expr) {
        let mut stack: Vec<(Pending, Vec<Pending>)> = Vec::new();
        let mut deps = self.pending_dependencies(file, expr);
        deps.reverse();
        let mut current = deps;
        loop {
            match current.pop() {
                Some(dep) => {
                    if self.memo.contains_key(&dep.def)
                        || self.in_progress_at.contains_key(&dep.def)
                    {
                        continue;
                    }
                    let mut inner = self.pending_dependencies(dep.file, &dep.expr);
                    inner.reverse();
                    self.enter(&dep.name, dep.def);
                    stack.push((dep, std::mem::replace(&mut current, inner)));
                }
                None => {
                    let Some((done, outer)) = stack.pop() else {
                        return;
                    };
                    // Every dependency is memoised now (or on the stack, a cycle).
                    let v = self.eval(done.file, &done.expr);
                    self.leave();
                    self.memo.entry(done.def).or_insert(v);
                    current = outer;
                }
            }
        }
    }

    /// Evaluates a field or constant definition once (memoised by its span),
    /// reporting a cycle when it depends on itself.
    pub fn eval_def(
        &mut self,
        name: &str,
        file: FileId,
        expr: &Expr,
        def: Span,
        use_span: Span,
    ) -> Option<Value> {
        if let Some(v) = self.memo.get(&def) {
            return v.clone();
        }
        if let Some(&pos) = self.in_progress_at.get(&def) {
            let chain = cycle_text(
                self.in_progress[pos..]
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .chain([name]),
            );
            let d = Diagnostic::error(
                codes::EXPR_CYCLE,
                format!("`{name}` is defined in terms of itself"),
            )
            .with_primary(use_span, "this refers back")
            .with_secondary(def, "defined here")
            .with_note(format!("cycle: {chain}"))
            .with_help("give one of these a value that does not depend on the others");
            self.diagnostics.push(d);
            self.memo.insert(def, None);
            return None;
        }
        self.enter(name, def);
        self.evaluate_dependencies_first(file, expr);
        let v = self.eval(file, expr);
        self.leave();
        // A cycle found deeper may have memoised this definition as failed already.
        self.memo.entry(def).or_insert(v);
        self.memo.get(&def).cloned().flatten()
    }
}

/// A definition still to evaluate.
struct Pending {
    name: String,
    file: FileId,
    expr: Expr,
    def: Span,
}

/// The most names a cycle note lists; a longer cycle shows its ends.
const CYCLE_NAMES_SHOWN: usize = 12;

/// `a -> b -> c -> a`; a long cycle as its first and last names with the count between.
fn cycle_text<'n>(names: impl Iterator<Item = &'n str>) -> String {
    let names: Vec<&str> = names.collect();
    if names.len() <= CYCLE_NAMES_SHOWN {
        return names.join(" -> ");
    }
    let half = CYCLE_NAMES_SHOWN / 2;
    format!(
        "{} -> ... ({} more) ... -> {}",
        names[..half].join(" -> "),
        names.len() - 2 * half,
        names[names.len() - half..].join(" -> ")
    )
}

trait NumberText {
    fn span_text_number(&self) -> String;
}

impl NumberText for Expr {
    /// The number of a `2 x` quantity, for the "write `2 * x`" hint.
    fn span_text_number(&self) -> String {
        match &self.kind {
            ExprKind::Number { text, .. } => text.clone(),
            _ => "value".into(),
        }
    }
}
