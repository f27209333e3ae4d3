// fassmc schema: the JSON Schema of one kind of file fassmc reads or writes.
#include <iostream>

#include "app/commands/commands.h"
#include "io/config_error.h"
#include "io/files.h"
#include "io/schema.h"

namespace fassmc {

int RunSchema(const SchemaArgs& args) {
  std::string text;
  if (args.list) {
    for (const std::string& name : SchemaNames()) text += name + "\n";
  } else if (args.name.empty()) {
    throw ConfigError("schema: expected a file kind (" + QuotedList(SchemaNames()) + ") or --list");
  } else {
    text = SchemaFor(args.name).dump(2) + "\n";
  }
  CheckOutputFile({"--out", args.out}, {});
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(args.out, text);
  }
  return 0;
}

}  // namespace fassmc
