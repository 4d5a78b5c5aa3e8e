#include "harbour/dataset/dataset.hpp"

#include "harbour/ann/random.hpp"
#include "harbour/common/error.hpp"
#include "harbour/logstore/reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <set>

namespace harbour::dataset {

namespace {

using json = nlohmann::json;

// The split's shuffles use a stream of their own, so that changing the split does not change
// the network's initial weights (which use the seed itself).
constexpr std::uint64_t split_stream = 0x9E3779B97F4A7C15ull;

struct file_closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

std::size_t ceil_count(double fraction, std::size_t n)
{
    // The 1e-12 guards against 0.25·n landing a hair above an integer by rounding.
    return static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(n) - 1e-12));
}

std::string join(const std::set<std::string>& names)
{
    std::string out;
    for (const auto& n : names) {
        out += (out.empty() ? "" : ", ") + (n.empty() ? std::string("(none)") : n);
    }
    return out;
}

template <class T> json array_of(const std::vector<T>& v)
{
    json a = json::array();
    for (const auto& e : v) {
        a.push_back(e);
    }
    return a;
}

} // namespace

condition_filter condition_from_string(std::string_view s)
{
    if (s == "calm") {
        return condition_filter::calm;
    }
    if (s == "waves") {
        return condition_filter::waves;
    }
    if (s == "all") {
        return condition_filter::all;
    }
    throw common::input_error(
        "--condition: '" + std::string(s) + "' is not one of calm, waves, all");
}

std::string_view to_string(condition_filter c)
{
    switch (c) {
    case condition_filter::calm:
        return "calm";
    case condition_filter::waves:
        return "waves";
    case condition_filter::all:
        return "all";
    }
    return "all";
}

split_kind split_from_string(std::string_view s)
{
    if (s == "random") {
        return split_kind::random;
    }
    if (s == "by-run") {
        return split_kind::by_run;
    }
    throw common::input_error("--split: '" + std::string(s) + "' is not one of random, by-run");
}

std::string_view to_string(split_kind k)
{
    return k == split_kind::random ? "random" : "by-run";
}

samples load(const std::string& db_path, const selection& sel, ann::feature_set features)
{
    const logstore::reader log(db_path);
    const auto all_runs = log.runs();

    std::vector<std::int64_t> ids;
    std::map<logstore::run_key, run_summary> chosen;
    std::vector<logstore::run_key> left_out;
    std::set<std::string> conditions, commanders;
    for (const auto& r : all_runs) {
        conditions.insert(r.condition);
        commanders.insert(r.commander);
        if (sel.condition != condition_filter::all && r.condition != to_string(sel.condition)) {
            continue;
        }
        if (!sel.commander.empty() && r.commander != sel.commander) {
            continue;
        }
        if (sel.only_docked && r.outcome.value_or("") != logstore::outcome_docked) {
            continue;
        }
        if (sel.only_complete && r.complete == false) {
            left_out.push_back(r.key());
            continue;
        }
        run_summary s;
        s.vessel_id = r.vessel_id;
        s.run_id = r.run_id;
        s.condition = r.condition;
        s.commander = r.commander;
        s.outcome = r.outcome.value_or("");
        s.complete = r.complete;
        s.psi0_rad = r.psi0;
        if (r.goal_x && r.goal_y && r.goal_psi) {
            s.berth = ann::berth_pose{*r.goal_x, *r.goal_y, *r.goal_psi};
        } else if (features == ann::feature_set::berth) {
            throw common::input_error(db_path + ": run " + logstore::to_string(r.key())
                + " has no docking goal logged; --features berth needs one");
        }
        chosen.emplace(r.key(), s);
        // runs() is ordered by run id: a run id shared by vessels comes in a row.
        if (ids.empty() || ids.back() != r.run_id) {
            ids.push_back(r.run_id);
        }
    }
    samples out;
    out.left_out_incomplete = left_out;
    const std::string wanted = "condition " + std::string(to_string(sel.condition))
        + (sel.commander.empty() ? "" : ", commander '" + sel.commander + "'")
        + (sel.only_docked ? ", docked only" : "");
    const std::string left_out_note = left_out.empty()
        ? std::string()
        : "; left out " + describe_left_out(out) + ", --allow-incomplete takes them";
    if (ids.empty()) {
        throw common::input_error(db_path + ": no runs match " + wanted + " (the log holds "
            + std::to_string(all_runs.size()) + " runs; conditions: " + join(conditions)
            + "; commanders: " + join(commanders) + left_out_note + ")");
    }

    // The run ids select every vessel's run of that id; the rows of runs not chosen (another
    // vessel's run of a chosen id) are dropped below.
    const auto rows = log.dataset(ids, {}, false, sel.only_complete, sel.label_source);
    out.features = features;
    out.source = db_path;
    const auto nf = static_cast<Eigen::Index>(ann::feature_quantities(features).size());
    out.x.resize(nf, static_cast<Eigen::Index>(rows.size()));
    out.y.resize(2, static_cast<Eigen::Index>(rows.size()));
    std::map<logstore::run_key, std::size_t> index_of;
    Eigen::Index n = 0;
    logstore::run_key key;
    for (const auto& row : rows) {
        key.vessel_id = row.vessel_id;
        key.run_id = row.run_id;
        auto it = chosen.find(key);
        if (it == chosen.end()) {
            continue;
        }
        const ann::motion_state st{row.x, row.y, row.psi, row.u, row.v, row.r};
        const Eigen::VectorXd f = ann::compute_features(features, st, it->second.berth);
        if (!f.allFinite() || !std::isfinite(row.rudder) || !std::isfinite(row.rpm)) {
            ++out.dropped_non_finite;
            continue;
        }
        auto [pos, inserted] = index_of.try_emplace(key, out.runs.size());
        if (inserted) {
            out.runs.push_back(it->second);
        }
        ++out.runs[pos->second].samples;
        out.x.col(n) = f;
        out.y(0, n) = row.rudder;
        out.y(1, n) = row.rpm;
        out.run_index.push_back(pos->second);
        out.step.push_back(row.step);
        ++n;
    }
    out.x.conservativeResize(Eigen::NoChange, n);
    out.y.conservativeResize(Eigen::NoChange, n);
    if (n == 0) {
        throw common::input_error(db_path + ": the " + std::to_string(chosen.size())
            + " runs matching " + wanted + " hold no samples (no state with "
            + "a command of the same step" + left_out_note + ")");
    }
    return out;
}

std::string describe_left_out(const samples& s)
{
    const auto n = s.left_out_incomplete.size();
    std::string out = std::to_string(n) + (n == 1 ? " incomplete run (" : " incomplete runs (");
    for (std::size_t i = 0; i < n; ++i) {
        if (i != 0) {
            out += ", ";
        }
        out += logstore::to_string(s.left_out_incomplete[i]);
    }
    out += ')';
    return out;
}

split make_split(const samples& s, const split_options& o)
{
    if (!(o.test_fraction > 0.0 && o.test_fraction < 1.0)) {
        throw common::input_error(
            "--test-fraction must be in (0, 1) (got " + std::to_string(o.test_fraction) + ")");
    }
    if (!(o.validation_fraction >= 0.0 && o.validation_fraction < 1.0)) {
        throw common::input_error("--validation-fraction must be in [0, 1) (got "
            + std::to_string(o.validation_fraction) + ")");
    }
    const std::size_t n = static_cast<std::size_t>(s.x.cols());
    if (n == 0) {
        throw common::input_error("empty dataset: nothing to split");
    }
    split sp;
    sp.options = o;
    ann::rng r(o.seed + split_stream);
    const bool want_val = o.validation_fraction > 0.0;

    if (o.kind == split_kind::random) {
        std::vector<std::size_t> idx(n);
        std::iota(idx.begin(), idx.end(), std::size_t{0});
        r.shuffle(idx);
        const std::size_t n_test = ceil_count(o.test_fraction, n);
        const std::size_t n_val = want_val ? ceil_count(o.validation_fraction, n - n_test) : 0;
        if (n_test + n_val >= n) {
            throw common::input_error("random split: " + std::to_string(n)
                + " samples are too few for a test" + (want_val ? ", a validation" : "")
                + " and a training part");
        }
        sp.test.assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n_test));
        sp.validation.assign(idx.begin() + static_cast<std::ptrdiff_t>(n_test),
            idx.begin() + static_cast<std::ptrdiff_t>(n_test + n_val));
        sp.train.assign(idx.begin() + static_cast<std::ptrdiff_t>(n_test + n_val), idx.end());
    } else {
        const std::size_t runs = s.runs.size();
        const std::size_t needed = want_val ? 3 : 2;
        if (runs < needed) {
            throw common::input_error("by-run split needs at least " + std::to_string(needed)
                + " runs (one each for "
                + (want_val ? "training, validation and test" : "training and test") + "); the "
                + "selected data has " + std::to_string(runs) + (runs == 1 ? " run" : " runs")
                + (want_val ? " (--validation-fraction 0 needs only 2)" : ""));
        }
        std::vector<std::size_t> order(runs);
        std::iota(order.begin(), order.end(), std::size_t{0});
        r.shuffle(order);
        std::size_t n_test = std::max<std::size_t>(1, ceil_count(o.test_fraction, runs));
        n_test = std::min(n_test, runs - (needed - 1));
        std::size_t n_val = want_val
            ? std::max<std::size_t>(1, ceil_count(o.validation_fraction, runs - n_test))
            : 0;
        n_val = std::min(n_val, runs - n_test - 1);
        std::vector<int> part(runs, 0); // 0 train, 1 validation, 2 test
        for (std::size_t k = 0; k < runs; ++k) {
            part[order[k]] = k < n_test ? 2 : k < n_test + n_val ? 1 : 0;
        }
        for (std::size_t k = 0; k < runs; ++k) {
            auto& ids = part[k] == 2 ? sp.test_runs
                : part[k] == 1       ? sp.validation_runs
                                     : sp.train_runs;
            ids.push_back(s.runs[k].run_id);
        }
        for (auto* ids : {&sp.train_runs, &sp.validation_runs, &sp.test_runs}) {
            std::sort(ids->begin(), ids->end());
        }
        for (std::size_t i = 0; i < n; ++i) {
            const int p = part[s.run_index[i]];
            (p == 2 ? sp.test : p == 1 ? sp.validation : sp.train).push_back(i);
        }
    }
    for (auto* v : {&sp.train, &sp.validation, &sp.test}) {
        std::sort(v->begin(), v->end());
    }
    return sp;
}

ann::split_data gather(const samples& s, const split& sp)
{
    auto take = [&](const std::vector<std::size_t>& idx, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
        x.resize(s.x.rows(), static_cast<Eigen::Index>(idx.size()));
        y.resize(s.y.rows(), static_cast<Eigen::Index>(idx.size()));
        for (std::size_t j = 0; j < idx.size(); ++j) {
            x.col(static_cast<Eigen::Index>(j)) = s.x.col(static_cast<Eigen::Index>(idx[j]));
            y.col(static_cast<Eigen::Index>(j)) = s.y.col(static_cast<Eigen::Index>(idx[j]));
        }
    };
    ann::split_data d;
    take(sp.train, d.x_train, d.y_train);
    take(sp.validation, d.x_validation, d.y_validation);
    take(sp.test, d.x_test, d.y_test);
    return d;
}

json data_json(const samples& s, const selection& sel)
{
    json runs = json::array();
    for (const auto& r : s.runs) {
        runs.push_back(json{{"run_id", r.run_id}, {"vessel_id", r.vessel_id},
            {"condition", r.condition}, {"commander", r.commander}, {"outcome", r.outcome},
            {"complete", r.complete ? json(*r.complete) : json(nullptr)}, {"psi0_rad", r.psi0_rad},
            {"samples", r.samples}});
    }
    json left_out = json::array();
    for (const auto& k : s.left_out_incomplete) {
        left_out.push_back(json{{"vessel_id", k.vessel_id}, {"run_id", k.run_id}});
    }
    return json{{"db", s.source}, {"condition", std::string(to_string(sel.condition))},
        {"commander", sel.commander.empty() ? json(nullptr) : json(sel.commander)},
        {"only_docked", sel.only_docked}, {"only_complete", sel.only_complete},
        {"label_source", sel.label_source.empty() ? json(nullptr) : json(sel.label_source)},
        {"feature_set", std::string(ann::to_string(s.features))}, {"samples", s.x.cols()},
        {"dropped_non_finite", s.dropped_non_finite}, {"runs", std::move(runs)},
        {"left_out_incomplete", std::move(left_out)}};
}

json split_json(const samples& s, const split& sp)
{
    (void)s;
    json j{{"kind", std::string(to_string(sp.options.kind))},
        {"test_fraction", sp.options.test_fraction},
        {"validation_fraction", sp.options.validation_fraction}, {"seed", sp.options.seed},
        {"samples",
            {{"train", sp.train.size()}, {"validation", sp.validation.size()},
                {"test", sp.test.size()}}}};
    if (sp.options.kind == split_kind::by_run) {
        j["train_runs"] = array_of(sp.train_runs);
        j["validation_runs"] = array_of(sp.validation_runs);
        j["test_runs"] = array_of(sp.test_runs);
    }
    return j;
}

void write_csv(const std::string& path, const samples& s, const split& sp)
{
    std::unique_ptr<std::FILE, file_closer> f(std::fopen(path.c_str(), "w"));
    if (!f) {
        throw common::input_error("cannot write " + path);
    }
    std::vector<const char*> part(static_cast<std::size_t>(s.x.cols()), "");
    for (auto i : sp.train) {
        part[i] = "train";
    }
    for (auto i : sp.validation) {
        part[i] = "validation";
    }
    for (auto i : sp.test) {
        part[i] = "test";
    }
    std::fprintf(f.get(), "run_id,step,part");
    for (const auto& q : ann::feature_quantities(s.features)) {
        std::fprintf(f.get(), ",%s_%s", q.name.c_str(),
            q.unit == "m/s"         ? "mps"
                : q.unit == "rad/s" ? "radps"
                                    : q.unit.c_str());
    }
    std::fprintf(f.get(), ",rudder_rad,rpm\n");
    for (Eigen::Index j = 0; j < s.x.cols(); ++j) {
        std::fprintf(f.get(), "%lld,%lld,%s",
            static_cast<long long>(s.runs[s.run_index[static_cast<std::size_t>(j)]].run_id),
            static_cast<long long>(s.step[static_cast<std::size_t>(j)]),
            part[static_cast<std::size_t>(j)]);
        for (Eigen::Index i = 0; i < s.x.rows(); ++i) {
            std::fprintf(f.get(), ",%.17g", s.x(i, j));
        }
        std::fprintf(f.get(), ",%.17g,%.17g\n", s.y(0, j), s.y(1, j));
    }
    if (std::ferror(f.get())) {
        throw common::input_error("error while writing " + path);
    }
}

} // namespace harbour::dataset
