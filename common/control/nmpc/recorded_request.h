#pragma once
// An NMPC request kept as test data, with the optimum a long solve found for it: the text format
// `fgctl bench convergence --record-hard` writes and tests/unit/nmpc/hard_requests_test.cc reads.
//   request <N> <seq>
//   x <n_x numbers>
//   v <n_v numbers>
//   states <(N + 1) n_x numbers>   (the warm start ξ(0..N), stage-major)
//   inputs <N n_u numbers>         (μ(0..N−1))
//   objective <J at the optimum>
//   u0 <n_u numbers>               (the optimum's first input)
// Numbers are written with 17 significant digits, so a request reads back exactly.
#include "common/control/nmpc/nmpc_client.h"

#include <cstdio>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::control::nmpc {

template <class Model>
struct RecordedRequest {
  int horizon = 0;
  std::int64_t seq = 0;
  typename Model::State x;
  typename Model::Reference v;
  Trajectory<Model> warm_start;
  double objective = 0.0;
  typename Model::Input first_input;
};

namespace detail {
inline void write_numbers(std::ostream& out, const char* name, const double* values, int count) {
  out << name;
  char text[32];
  for (int i = 0; i < count; ++i) {
    std::snprintf(text, sizeof text, " %.17g", values[i]);
    out << text;
  }
  out << '\n';
}
inline std::vector<double> read_numbers(std::istream& in, const std::string& name, int count) {
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("recorded request: '" + name + "' line missing");
  std::istringstream fields(line);
  std::string word;
  fields >> word;
  if (word != name) throw std::runtime_error("recorded request: expected '" + name + "', read '" + word + "'");
  std::vector<double> values;
  for (double value; fields >> value;) values.push_back(value);
  if (static_cast<int>(values.size()) != count)
    throw std::runtime_error("recorded request: '" + name + "' has " + std::to_string(values.size()) +
                             " numbers, not " + std::to_string(count));
  return values;
}
}  // namespace detail

template <class Model>
void write_recorded_request(std::ostream& out, const RecordedRequest<Model>& r) {
  constexpr int NX = Model::kStates, NU = Model::kInputs;
  out << "request " << r.horizon << ' ' << r.seq << '\n';
  detail::write_numbers(out, "x", r.x.data(), NX);
  detail::write_numbers(out, "v", r.v.data(), static_cast<int>(r.v.size()));
  std::vector<double> states, inputs;
  for (const auto& s : r.warm_start.states) states.insert(states.end(), s.data(), s.data() + NX);
  for (const auto& u : r.warm_start.inputs) inputs.insert(inputs.end(), u.data(), u.data() + NU);
  detail::write_numbers(out, "states", states.data(), static_cast<int>(states.size()));
  detail::write_numbers(out, "inputs", inputs.data(), static_cast<int>(inputs.size()));
  detail::write_numbers(out, "objective", &r.objective, 1);
  detail::write_numbers(out, "u0", r.first_input.data(), NU);
}

// The next request of the stream; false at its end. Throws std::runtime_error on a malformed one.
template <class Model>
bool read_recorded_request(std::istream& in, RecordedRequest<Model>* r) {
  constexpr int NX = Model::kStates, NU = Model::kInputs;
  std::string line;
  while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
  }
  if (!in) return false;
  std::istringstream head(line);
  std::string word;
  if (!(head >> word >> r->horizon >> r->seq) || word != "request" || r->horizon < 1 || r->horizon > 1000)
    throw std::runtime_error("recorded request: bad header '" + line + "'");
  const auto x = detail::read_numbers(in, "x", NX);
  const auto v = detail::read_numbers(in, "v", static_cast<int>(r->v.size()));
  const auto states = detail::read_numbers(in, "states", (r->horizon + 1) * NX);
  const auto inputs = detail::read_numbers(in, "inputs", r->horizon * NU);
  r->objective = detail::read_numbers(in, "objective", 1)[0];
  const auto u0 = detail::read_numbers(in, "u0", NU);
  for (int i = 0; i < NX; ++i) r->x(i) = x[static_cast<std::size_t>(i)];
  for (int i = 0; i < static_cast<int>(r->v.size()); ++i) r->v(i) = v[static_cast<std::size_t>(i)];
  for (int i = 0; i < NU; ++i) r->first_input(i) = u0[static_cast<std::size_t>(i)];
  r->warm_start.states.assign(static_cast<std::size_t>(r->horizon) + 1, Model::State::Zero());
  r->warm_start.inputs.assign(static_cast<std::size_t>(r->horizon), Model::Input::Zero());
  for (int k = 0; k <= r->horizon; ++k)
    for (int i = 0; i < NX; ++i)
      r->warm_start.states[static_cast<std::size_t>(k)](i) = states[static_cast<std::size_t>(k * NX + i)];
  for (int k = 0; k < r->horizon; ++k)
    for (int i = 0; i < NU; ++i)
      r->warm_start.inputs[static_cast<std::size_t>(k)](i) = inputs[static_cast<std::size_t>(k * NU + i)];
  return true;
}

}  // namespace fg::control::nmpc
