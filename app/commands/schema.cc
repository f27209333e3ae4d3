// fassmc schema: the JSON Schema of one kind of input file.
#include <iostream>

#include "app/commands/commands.h"
#include "io/files.h"
#include "io/schema.h"

namespace fassmc {

int RunSchema(const SchemaArgs& args) {
  const std::string text = SchemaFor(args.name).dump(2) + "\n";
  CheckOutputFile({"--out", args.out}, {});
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(args.out, text);
  }
  return 0;
}

}  // namespace fassmc
