/// `wsmoe schema`: the config schema as GET /api/config/schema serves it, and docs/config.md's key tables.
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/input.hpp"
#include "experiment/config_schema.hpp"
#include "experiment/outputs.hpp"

namespace wsmoe::cli {
namespace {

struct SchemaArgs {
  std::string doc_path;
};

int schema_command(const SchemaArgs& args) {
  return guarded([&] {
    if (args.doc_path.empty()) {
      std::cout << schema_to_json().dump(2) << "\n";
      return 0;
    }
    std::ifstream in(args.doc_path, std::ios::binary);
    if (!in) throw InputError(args.doc_path + ": cannot read the file");
    std::ostringstream text;
    text << in.rdbuf();
    const std::string updated = with_generated_key_tables(text.str());
    if (updated == text.str()) return 0;
    write_file_atomically(args.doc_path, updated);
    std::cout << "updated the key tables of " << args.doc_path << "\n";
    return 0;
  });
}

}  // namespace

void register_schema_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* command = app.add_subcommand("schema", "Print the config schema (JSON), or regenerate a doc's key tables");
  SchemaArgs& args = command_args<SchemaArgs>(*command, dispatch, schema_command);
  command->add_option("--doc", args.doc_path,
                      "rewrite the <!-- generated: keys ... --> blocks of this Markdown file (docs/config.md)");
}

}  // namespace wsmoe::cli
