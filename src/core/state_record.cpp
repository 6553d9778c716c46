// StateRecord reads for a restore: named entries with their lengths checked.
#include "sphflood/core/state_record.hpp"

#include "sphflood/core/error.hpp"

namespace sphflood {

namespace {

std::string checkpoint(const StateRecord& r) { return r.source.empty() ? "checkpoint" : "checkpoint " + r.source; }

template <class T>
const T& find_entry(const StateRecord& r, const std::map<std::string, T>& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end())
    throw InputError(checkpoint(r) + ": \"" + key +
                     "\" is missing (a checkpoint of another run or of another version of sphflood)");
  return it->second;
}

template <class V>
const V& with_length(const StateRecord& r, const V& v, const std::string& key, std::size_t length) {
  if (length != StateRecord::kAnyLength && v.size() != length)
    throw InputError(checkpoint(r) + ": \"" + key + "\" has " + std::to_string(v.size()) +
                     " values where this run expects " + std::to_string(length) +
                     " (a checkpoint of another run or of another version of sphflood)");
  return v;
}

}  // namespace

const std::vector<double>& StateRecord::array(const std::string& key, std::size_t length) const {
  return with_length(*this, find_entry(*this, arrays, key), key, length);
}

const std::vector<std::int64_t>& StateRecord::integer_list(const std::string& key, std::size_t length) const {
  return with_length(*this, find_entry(*this, integers, key), key, length);
}

double StateRecord::scalar(const std::string& key) const { return find_entry(*this, scalars, key); }

}  // namespace sphflood
