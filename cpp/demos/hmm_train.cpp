// Standalone C++ demo (no Python): read sequences from CSV files (one sequence per file, one frame per row)
// or from a JSON file {"sequences": [[[...], ...], ...]}, train a Gaussian HMM (HTK init + Baum-Welch), write
// the model file, and print the log-likelihood and the Viterbi path of a test sequence.
//
//   hmmotion_hmm_train [--states K] [--cov diag|full] [--topology ltr|ergodic] [--iter N] [--out model.json]
//                      [--test test.csv] train1.csv train2.csv ...   (or train.json)
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/durations.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/viterbi.hpp"
#include "hmmotion/io/json.hpp"

using namespace hmmotion;

namespace {

MatrixR read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidArgument(path, "cannot open the file");
  std::vector<std::vector<double>> rows;
  std::string line;
  size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> row;
    bool numeric = true;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) numeric = false;
      row.push_back(v);
    }
    if (!numeric) {
      if (rows.empty()) continue;  // a header line
      throw InvalidArgument(path, detail::concat("line ", lineno, " is not numeric"));
    }
    if (!rows.empty() && row.size() != rows[0].size())
      throw InvalidArgument(path, detail::concat("line ", lineno, " has ", row.size(), " columns, expected ",
                                                 rows[0].size()));
    rows.push_back(row);
  }
  if (rows.empty()) throw InvalidArgument(path, "no data rows");
  MatrixR x(static_cast<Index>(rows.size()), static_cast<Index>(rows[0].size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j) x(static_cast<Index>(i), static_cast<Index>(j)) = rows[i][j];
  return x;
}

std::vector<MatrixR> read_json_sequences(const std::string& path) {
  const auto doc = io::read_json_file(path);
  if (!doc.is_object()) throw InvalidArgument(path, "expected an object with \"sequences\"");
  const auto& seqs = io::get(doc.as_object(), "sequences", path);
  if (!seqs.is_array()) throw InvalidArgument(path, "\"sequences\" must be a list of T x D lists");
  std::vector<MatrixR> out;
  for (size_t i = 0; i < seqs.as_array().size(); ++i)
    out.push_back(io::get_matrix(seqs.as_array()[i], path + ": sequences[" + std::to_string(i) + "]"));
  return out;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int usage() {
  std::cerr << "usage: hmmotion_hmm_train [--states K] [--cov diag|full] [--topology ltr|ergodic] [--iter N]\n"
               "                          [--out model.json] [--test test.csv] train1.csv ... | train.json\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Index states = 10;
  std::string cov = "diag", topology = "ltr", out = "model.json", test;
  int iters = 50;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InvalidArgument(a, "expected a value");
      return argv[++i];
    };
    try {
      if (a == "--states")
        states = std::stol(next());
      else if (a == "--cov")
        cov = next();
      else if (a == "--topology")
        topology = next();
      else if (a == "--iter")
        iters = std::stoi(next());
      else if (a == "--out")
        out = next();
      else if (a == "--test")
        test = next();
      else if (a == "-h" || a == "--help")
        return usage();
      else
        inputs.push_back(a);
    } catch (const std::exception& e) {
      std::cerr << "error: " << a << ": " << e.what() << "\n";
      return usage();
    }
  }
  if (inputs.empty()) return usage();
  try {
    std::vector<MatrixR> data;
    for (const auto& f : inputs) {
      if (ends_with(f, ".json")) {
        auto more = read_json_sequences(f);
        data.insert(data.end(), more.begin(), more.end());
      } else {
        data.push_back(read_csv(f));
      }
    }
    SeqList seqs;
    for (const auto& x : data) seqs.push_back(as_seq(x));
    const hmm::Topology topo =
        topology == "ergodic" ? hmm::Topology::ergodic(states) : hmm::Topology::left_to_right(states);
    auto model = hmm::GaussianHMM::make(topo, seqs[0].cols(), hmm::covariance_type_from_string(cov, "--cov"));
    model.var_floor = 1e-3 * hmm::global_variance(seqs, {});
    hmm::TrainWorkspace ws;
    const hmm::InitResult init = hmm::init_segmental(model, seqs, {}, 20, ws);
    hmm::TrainSettings settings;
    settings.n_iter = iters;
    const hmm::TrainResult r = hmm::baum_welch(model, seqs, {}, settings, ws);
    std::cout << "trained " << states << "-state " << topology << " HMM (" << cov << ") on " << seqs.size()
              << " sequences of dimension " << seqs[0].cols() << "\n";
    std::cout << "  HTK init: " << init.n_iter << " re-segmentation passes, converged "
              << (init.converged ? "yes" : "no") << "\n";
    std::cout << "  Baum-Welch: " << r.n_iter << " iterations, converged " << (r.converged ? "yes" : "no")
              << ", log-likelihood " << r.history.front() << " -> " << r.history.back() << "\n";
    io::HMMFile file;
    file.model = model;
    file.durations = hmm::mean_viterbi_durations(model, seqs, {}, ws.prepared, ws.fb);
    file.metadata["trained_by"] = "hmmotion_hmm_train";
    io::save_hmm(out, file);
    std::cout << "  wrote " << out << "\n";
    if (!test.empty()) {
      const MatrixR x = read_csv(test);
      hmm::check_sequence(model, x, test.c_str());
      const hmm::PreparedModel prepared(model);
      hmm::Workspace fb;
      const double ll = hmm::forward_log_likelihood(model, prepared, fb, x);
      VectorI path;
      const double lp = hmm::viterbi(model, prepared, fb, x, path);
      std::cout << "test " << test << ": log-likelihood " << ll << ", best path log-probability " << lp << "\n  path:";
      for (Index t = 0; t < path.size(); ++t) std::cout << ' ' << path(t);
      std::cout << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
