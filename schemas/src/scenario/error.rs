//! Why a scenario could not be loaded, and each impossible value located in its file.

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {file}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The text is not TOML of the scenario's shape; the parser's message carries the
    /// line, the column and a snippet.
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    /// The file parsed, but values are impossible.
    #[error("{file}: invalid scenario:\n{}", format_problems(.problems))]
    Invalid {
        file: String,
        problems: Vec<Problem>,
    },
}

/// One impossible value, located where the file allows.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key path, e.g. `fleet.model.mass_kg`.
    pub key: String,
    /// 1-based line and column of the key's value, when it is written in the file.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

fn format_problems(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| match p.location {
            Some((line, col)) => format!("  line {line}, column {col}: `{}` {}", p.key, p.message),
            None => format!("  `{}` {}", p.key, p.message),
        })
        .collect::<Vec<_>>()
        .join("\n")
}
