// fassmc export-fuzzy and fuzzy-eval: a FASSMC run's fuzzy system as a
// .fis or .fll file, and such a file evaluated by the project's own fuzzy
// system (io/fuzzy_files.h has the formats).
#include <iostream>

#include "app/commands/commands.h"
#include "app/jobs/progress.h"
#include "io/csv.h"
#include "io/files.h"
#include "io/fuzzy_files.h"

namespace fassmc {

int RunExportFuzzy(const ExportFuzzyArgs& args) {
  const FuzzyFileFormat format = FuzzyFileFormatOf("--out", args.out);
  CheckOutputFile({"--out", args.out}, {{"--in", args.in}});
  const FuzzySnapshot s = ReadFuzzySnapshot(args.in);
  WriteFileAtomic(args.out, format == FuzzyFileFormat::kFis ? FisText(s) : FllText(s));
  Reporter("export-fuzzy", args.quiet)
      .Result("%s at t = %g s: %d inputs, %d %s memberships each, %d rules (%s); wrote %s", s.controller.c_str(), s.t,
              s.inputs, s.fuzzy.count, MembershipName(s.fuzzy.membership),
              s.fuzzy.structure == FuzzyStructure::kGrid ? s.num_rules() : s.num_rules() * s.inputs,
              FuzzyStructureName(s.fuzzy.structure), args.out.c_str());
  return 0;
}

int RunFuzzyEval(const FuzzyEvalArgs& args) {
  if (!args.out.empty()) CheckOutputFile({"--out", args.out}, {{"--fis", args.fis}, {"--in", args.in}});
  const FuzzySnapshot s = ReadFuzzyFile("--fis", args.fis);
  const CsvTable in = ReadCsv(args.in);
  std::vector<int> columns;
  std::vector<std::string> header;
  for (int i = 0; i < s.inputs; ++i) {
    columns.push_back(in.Column("s" + std::to_string(i + 1)));
    header.push_back("u" + std::to_string(i + 1));
  }
  const FuzzyEvaluator eval(s);
  std::vector<std::vector<double>> rows(in.rows.size(), std::vector<double>(s.inputs));
  std::vector<double> x(s.inputs);
  for (size_t r = 0; r < in.rows.size(); ++r) {
    for (int i = 0; i < s.inputs; ++i) x[i] = in.rows[r][columns[i]];
    eval.Evaluate(x.data(), rows[r].data());
  }
  const std::string text = FormatCsv(header, rows);
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(args.out, text);
    Reporter("fuzzy-eval", args.quiet)
        .Result("%zu rows through %s (%d inputs, %s, %s); wrote %s", rows.size(), args.fis.c_str(), s.inputs,
                MembershipName(s.fuzzy.membership), FuzzyStructureName(s.fuzzy.structure), args.out.c_str());
  }
  return 0;
}

}  // namespace fassmc
