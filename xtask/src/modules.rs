//! `cargo xtask modules`: each crate's module graph, and the circles in it.
//!
//! A module is a file module or an inline `mod name { .. }` (test modules, `#[cfg(test)]`, are
//! left out). Module A uses module B when A names a path that resolves into B: `crate::..`,
//! `super::..`, `self::..` or a child module's name, in `use` items, in code and in macro
//! arguments that parse as expressions; a name re-exported with `pub use` resolves to where it
//! is defined. A use between a module and one of its ancestors is the tree itself and is not an
//! edge; any other use is an edge between the two siblings under their closest common ancestor.
//! A circle is a strongly connected set of two or more siblings.
//!
//! Written here rather than taken from `cargo-modules`, which builds rust-analyzer (minutes on
//! two cores); this reads the sources with `syn`, which the workspace already builds.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// A module's absolute path inside its crate, `[]` for the crate root.
type ModPath = Vec<String>;

/// One module: its children and what it names.
#[derive(Default)]
struct Module {
    file: PathBuf,
    children: BTreeSet<String>,
    /// Re-exported names: `pub use a::b::X as Y` maps `Y` to `a::b::X` (resolved later).
    reexports: HashMap<String, Vec<String>>,
    /// Paths named in the module's own code, as written.
    paths: Vec<Vec<String>>,
}

/// The modules of one crate, keyed by path.
pub struct Crate {
    name: String,
    /// What file names in the report are relative to.
    root: PathBuf,
    modules: BTreeMap<ModPath, Module>,
}

/// A use between two sibling modules, with one path that makes it.
#[derive(Clone)]
struct Edge {
    parent: ModPath,
    from: String,
    to: String,
    example: String,
}

impl Crate {
    /// Reads the crate whose root file is `root` (`src/lib.rs` or `src/main.rs`).
    pub fn read(name: &str, root: &Path) -> Result<Self, String> {
        let mut krate = Crate {
            name: name.to_string(),
            root: PathBuf::new(),
            modules: BTreeMap::new(),
        };
        let file = parse_file(root)?;
        let dir = root.parent().unwrap_or(Path::new(".")).to_path_buf();
        krate.add_items(Vec::new(), root, &dir, &file.items)?;
        Ok(krate)
    }

    fn add_items(
        &mut self,
        path: ModPath,
        file: &Path,
        child_dir: &Path,
        items: &[syn::Item],
    ) -> Result<(), String> {
        let mut module = Module {
            file: file.to_path_buf(),
            ..Module::default()
        };
        let mut collector = PathCollector::default();
        for item in items {
            match item {
                syn::Item::Mod(m) if is_cfg_test(&m.attrs) => {}
                syn::Item::Mod(m) => {
                    let name = m.ident.to_string();
                    module.children.insert(name.clone());
                    let mut child = path.clone();
                    child.push(name.clone());
                    match &m.content {
                        Some((_, inner)) => {
                            self.add_items(child, file, &child_dir.join(&name), inner)?
                        }
                        None => {
                            let child_file = module_file(file, child_dir, &name, &m.attrs)?;
                            let parsed = parse_file(&child_file)?;
                            let dir = if child_file.ends_with("mod.rs")
                                || path_attr(&m.attrs).is_some()
                            {
                                child_file.parent().unwrap_or(child_dir).to_path_buf()
                            } else {
                                child_dir.join(&name)
                            };
                            self.add_items(child, &child_file, &dir, &parsed.items)?;
                        }
                    }
                }
                syn::Item::Use(u) => {
                    let mut flat = Vec::new();
                    flatten_use(&u.tree, &mut Vec::new(), &mut flat);
                    for (full, alias) in flat {
                        if !matches!(u.vis, syn::Visibility::Inherited) {
                            if let Some(alias) = alias {
                                module.reexports.insert(alias, full.clone());
                            }
                        }
                        collector.paths.push(full);
                    }
                }
                other => collector.visit_item(other),
            }
        }
        module.paths = collector.paths;
        self.modules.insert(path, module);
        Ok(())
    }

    /// Resolves a path named in module `at` to the module it lands in, following re-exports.
    fn resolve(&self, at: &ModPath, path: &[String]) -> Option<ModPath> {
        self.resolve_at(at, path, 0)
    }

    /// `depth` counts the re-exports followed, so that a loop of them ends.
    fn resolve_at(&self, at: &ModPath, path: &[String], depth: usize) -> Option<ModPath> {
        let mut base: ModPath = at.clone();
        let mut rest = path;
        match rest.first().map(String::as_str) {
            Some("crate") => {
                base.clear();
                rest = &rest[1..];
            }
            Some("self") => rest = &rest[1..],
            Some("super") => {
                while rest.first().map(String::as_str) == Some("super") {
                    base.pop()?;
                    rest = &rest[1..];
                }
            }
            Some(first) if self.modules.get(at)?.children.contains(first) => {}
            _ => return None,
        }
        self.land(base, rest, depth)
    }

    fn land(&self, mut module: ModPath, rest: &[String], depth: usize) -> Option<ModPath> {
        for (i, segment) in rest.iter().enumerate() {
            let node = self.modules.get(&module)?;
            if node.children.contains(segment) {
                module.push(segment.clone());
                continue;
            }
            // An item of `module`: a re-export leads on to where it is defined.
            if let Some(target) = node.reexports.get(segment) {
                let mut full = target.clone();
                full.extend_from_slice(&rest[i + 1..]);
                if depth < 8 {
                    if let Some(landed) = self.resolve_at(&module, &full, depth + 1) {
                        return Some(landed);
                    }
                }
            }
            return Some(module);
        }
        Some(module)
    }

    fn edges(&self) -> Vec<Edge> {
        let mut edges = Vec::new();
        for (at, module) in &self.modules {
            for path in &module.paths {
                let Some(target) = self.resolve(at, path) else {
                    continue;
                };
                let common = at.iter().zip(&target).take_while(|(a, b)| a == b).count();
                if common == at.len() || common == target.len() {
                    continue; // a module and its ancestor or descendant
                }
                edges.push(Edge {
                    parent: at[..common].to_vec(),
                    from: at[common].clone(),
                    to: target[common].clone(),
                    example: format!("{}: {}", self.display_file(at), path.join("::")),
                });
            }
        }
        edges
    }

    fn display_file(&self, module: &ModPath) -> String {
        let file = &self.modules[module].file;
        file.strip_prefix(&self.root)
            .unwrap_or(file)
            .display()
            .to_string()
    }

    /// The graph as text, and the circles found (each a list of sibling names with examples).
    pub fn report(&self) -> (String, Vec<String>) {
        let mut by_parent: BTreeMap<ModPath, BTreeMap<String, BTreeMap<String, String>>> =
            BTreeMap::new();
        for e in self.edges() {
            by_parent
                .entry(e.parent)
                .or_default()
                .entry(e.from)
                .or_default()
                .entry(e.to)
                .or_insert(e.example);
        }
        let mut text = String::new();
        let mut circles = Vec::new();
        for (parent, graph) in &by_parent {
            let scope = if parent.is_empty() {
                self.name.clone()
            } else {
                format!("{}::{}", self.name, parent.join("::"))
            };
            let _ = writeln!(text, "{scope}");
            for (from, tos) in graph {
                let names: Vec<&str> = tos.keys().map(String::as_str).collect();
                let _ = writeln!(text, "  {from} -> {}", names.join(", "));
            }
            for component in strongly_connected(graph) {
                let mut line = format!("circle in {scope}: {}", component.join(" <-> "));
                for from in &component {
                    for (to, example) in &graph[from] {
                        if component.contains(to) {
                            let _ = write!(line, "\n    {from} -> {to} ({example})");
                        }
                    }
                }
                circles.push(line);
            }
        }
        (text, circles)
    }
}

/// Tarjan's algorithm; returns the components of two or more nodes, sorted.
fn strongly_connected(graph: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        graph: &'a BTreeMap<String, BTreeMap<String, String>>,
        index: HashMap<&'a str, usize>,
        low: HashMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        let i = s.index.len();
        s.index.insert(v, i);
        s.low.insert(v, i);
        s.stack.push(v);
        s.on_stack.insert(v);
        if let Some(tos) = s.graph.get(v) {
            for w in tos.keys() {
                let w = w.as_str();
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let lw = s.low[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if s.on_stack.contains(w) {
                    let iw = s.index[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        graph,
        index: HashMap::new(),
        low: HashMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

fn parse_file(path: &Path) -> Result<syn::File, String> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    syn::parse_file(&text).map_err(|e| format!("cannot parse {}: {e}", path.display()))
}

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg")
            && a.parse_args::<syn::Ident>()
                .is_ok_and(|ident| ident == "test")
    })
}

fn path_attr(attrs: &[syn::Attribute]) -> Option<String> {
    attrs.iter().find_map(|a| match &a.meta {
        syn::Meta::NameValue(nv) if nv.path.is_ident("path") => match &nv.value {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(s),
                ..
            }) => Some(s.value()),
            _ => None,
        },
        _ => None,
    })
}

/// The file of `mod name;` declared in `file`, whose child modules live in `dir`.
fn module_file(
    file: &Path,
    dir: &Path,
    name: &str,
    attrs: &[syn::Attribute],
) -> Result<PathBuf, String> {
    if let Some(p) = path_attr(attrs) {
        return Ok(file.parent().unwrap_or(dir).join(p));
    }
    let flat = dir.join(format!("{name}.rs"));
    let nested = dir.join(name).join("mod.rs");
    [flat.clone(), nested]
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(|| {
            format!(
                "module `{name}`: neither {} nor {name}/mod.rs",
                flat.display()
            )
        })
}

/// `use a::{b, c::d as e}` as `(a::b, Some(b))`, `(a::c::d, Some(e))`; globs end in `*`.
fn flatten_use(
    tree: &syn::UseTree,
    prefix: &mut Vec<String>,
    out: &mut Vec<(Vec<String>, Option<String>)>,
) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten_use(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let name = n.ident.to_string();
            let mut full = prefix.clone();
            if name != "self" {
                full.push(name.clone());
            }
            let alias = if name == "self" {
                prefix.last().cloned()
            } else {
                Some(name)
            };
            out.push((full, alias));
        }
        syn::UseTree::Rename(r) => {
            let mut full = prefix.clone();
            full.push(r.ident.to_string());
            out.push((full, Some(r.rename.to_string())));
        }
        syn::UseTree::Glob(_) => out.push((prefix.clone(), None)),
        syn::UseTree::Group(g) => {
            for t in &g.items {
                flatten_use(t, prefix, out);
            }
        }
    }
}

/// Every path in the code it visits, macro arguments included where they parse as expressions.
#[derive(Default)]
struct PathCollector {
    paths: Vec<Vec<String>>,
}

impl<'ast> Visit<'ast> for PathCollector {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        self.paths
            .push(path.segments.iter().map(|s| s.ident.to_string()).collect());
        syn::visit::visit_path(self, path);
    }

    fn visit_item_mod(&mut self, _: &'ast syn::ItemMod) {
        // Inline modules inside functions are not part of the tree; their paths are skipped.
    }

    fn visit_attribute(&mut self, _: &'ast syn::Attribute) {}

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        let args = mac.parse_body_with(
            syn::punctuated::Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated,
        );
        if let Ok(args) = args {
            for expr in &args {
                self.visit_expr(expr);
            }
        }
        syn::visit::visit_macro(self, mac);
    }
}

/// The workspace's crates with a Rust root file, as `(name, root file)`.
pub fn workspace_crates(root: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let manifest = fs::read_to_string(root.join("Cargo.toml"))
        .map_err(|e| format!("cannot read the workspace Cargo.toml: {e}"))?;
    let value: toml::Table =
        toml::from_str(&manifest).map_err(|e| format!("workspace Cargo.toml: {e}"))?;
    let members = value
        .get("workspace")
        .and_then(|w| w.get("members"))
        .and_then(|m| m.as_array())
        .ok_or("the workspace Cargo.toml lists no members")?;
    let mut crates = Vec::new();
    for member in members.iter().filter_map(|m| m.as_str()) {
        let dir = root.join(member);
        for file in ["src/lib.rs", "src/main.rs"] {
            if dir.join(file).is_file() {
                crates.push((format!("{member} ({file})"), dir.join(file)));
            }
        }
    }
    Ok(crates)
}

/// Prints every crate's module graph; `Err` lists the circles.
pub fn run(root: &Path, verbose: bool) -> Result<(), String> {
    let root = root
        .canonicalize()
        .map_err(|e| format!("{}: {e}", root.display()))?;
    let mut circles = Vec::new();
    for (name, file) in workspace_crates(&root)? {
        let mut krate = Crate::read(&name, &file)?;
        krate.root = root.clone();
        let (text, found) = krate.report();
        if verbose {
            print!("{text}");
        }
        circles.extend(found);
    }
    if circles.is_empty() {
        println!("no circles between sibling modules");
        Ok(())
    } else {
        Err(format!(
            "{} circle(s):\n{}",
            circles.len(),
            circles.join("\n")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, file: &str, text: &str) {
        let path = dir.join(file);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    }

    fn circles_of(files: &[(&str, &str)]) -> Vec<String> {
        let dir = std::env::temp_dir().join(format!(
            "xtask-modules-{}-{}",
            std::process::id(),
            files.len() + files.iter().map(|f| f.1.len()).sum::<usize>()
        ));
        let _ = fs::remove_dir_all(&dir);
        for (file, text) in files {
            write(&dir, file, text);
        }
        let krate = Crate::read("t", &dir.join("lib.rs")).unwrap();
        let _ = fs::remove_dir_all(&dir);
        krate.report().1
    }

    #[test]
    fn finds_a_circle_through_a_reexport() {
        let circles = circles_of(&[
            ("lib.rs", "mod a; mod b; pub use a::Thing;"),
            (
                "a.rs",
                "pub struct Thing; fn f() -> crate::b::Other { todo!() }",
            ),
            ("b.rs", "pub struct Other(crate::Thing);"),
        ]);
        assert_eq!(circles.len(), 1, "{circles:?}");
        assert!(
            circles[0].starts_with("circle in t: a <-> b"),
            "{circles:?}"
        );
    }

    #[test]
    fn parent_and_child_uses_are_no_circle() {
        let circles = circles_of(&[
            ("lib.rs", "mod a; pub struct Root; fn g() { a::f(); }"),
            (
                "a/mod.rs",
                "mod x; mod y; pub fn f() -> super::Root { x::h(); todo!() }",
            ),
            ("a/x.rs", "pub fn h() { let _ = super::y::K; }"),
            (
                "a/y.rs",
                "pub const K: u8 = 0; fn k() -> crate::Root { todo!() }",
            ),
        ]);
        assert!(circles.is_empty(), "{circles:?}");
    }

    #[test]
    fn finds_a_circle_between_nested_siblings_in_macros() {
        let circles = circles_of(&[
            ("lib.rs", "mod p;"),
            ("p/mod.rs", "mod x; mod y;"),
            ("p/x.rs", "fn f() { println!(\"{}\", super::y::K); }"),
            (
                "p/y.rs",
                "pub const K: u8 = 0; fn g() { assert!(matches!(1, super::x::L)); }",
            ),
        ]);
        assert_eq!(circles.len(), 1, "{circles:?}");
        assert!(
            circles[0].starts_with("circle in t::p: x <-> y"),
            "{circles:?}"
        );
    }

    #[test]
    fn test_modules_are_left_out() {
        let circles = circles_of(&[
            ("lib.rs", "mod a; mod b;"),
            ("a.rs", "pub fn f() { crate::b::g() }"),
            (
                "b.rs",
                "pub fn g() {} #[cfg(test)] mod tests { fn t() { crate::a::f() } }",
            ),
        ]);
        assert!(circles.is_empty(), "{circles:?}");
    }
}
