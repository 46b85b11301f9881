#pragma once
// Reading input decks: YAML (yaml-cpp) validated against a Schema. Every
// problem is collected and reported with file:line:col and the full key
// path; nothing runs until the deck is clean.
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/params.hpp"
#include "sqdem/schema.hpp"

namespace sqdem {

struct DeckIssue {
  std::string file;  // deck file, or "--set" for a command-line override
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;    // 1-based; 0 when unknown
  std::string key_path;
  std::string message;
  std::string str() const;  // "deck.yaml:3:5: error: gas.dt: ..."
};

class DeckError : public std::runtime_error {
 public:
  explicit DeckError(std::vector<DeckIssue> issues);
  const std::vector<DeckIssue>& issues() const { return issues_; }

 private:
  std::vector<DeckIssue> issues_;
};

// Looks up the schema of a model named in a deck (implemented by Registry).
class ModelResolver {
 public:
  virtual ~ModelResolver() = default;
  // The schema of `name` in `category`; on failure returns nullptr and sets
  // `problem` to a message (unknown name with known ones and nearest match,
  // dlopen failure with dlerror(), ABI mismatch).
  virtual const Schema* model_schema(const std::string& category, const std::string& name,
                                     std::string& problem) = 0;
};

class Deck {
 public:
  // Loads and validates; throws DeckError listing every problem.
  // `overrides` are "key.path=value" strings (the CLI's --set), applied
  // before validation; list elements are addressed by index ("observers.0.every").
  static Deck load_file(const std::string& path, const Schema& schema, ModelResolver& models,
                        const std::vector<std::string>& overrides = {});
  static Deck load_string(const std::string& text, const std::string& name, const Schema& schema,
                          ModelResolver& models, const std::vector<std::string>& overrides = {});

  const Params& root() const { return root_; }
  const std::string& file() const { return file_; }
  // The resolved deck (every default filled in) as YAML text.
  std::string resolved_yaml() const;

 private:
  static Deck from_node(YAML::Node input, const std::string& name, const Schema& schema,
                        ModelResolver& models, const std::vector<std::string>& overrides);
  Params root_;
  std::string file_;
};

// Validates one node against a schema, appending to `issues`; returns the
// resolved node. Exposed for models that validate sub-structures themselves.
// Issues under `overridden_paths` (keys set by --set) are attributed to "--set".
YAML::Node validate_node(const YAML::Node& input, const Schema& schema, const std::string& path,
                         const std::string& file, ModelResolver& models, std::vector<DeckIssue>& issues,
                         const std::vector<std::string>& overridden_paths = {});

}  // namespace sqdem
