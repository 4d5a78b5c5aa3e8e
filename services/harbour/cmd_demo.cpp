// `harbour demo [--out DIR]`: the whole paper in one command. Campaigns of the demonstrator in
// calm water and waves (Table 3), the paper's network (5 × 15, ReLU, 5000 epochs) trained for each
// condition, the four predictions of Table 4 plus headings nobody tuned for, the demonstrator's
// own runs from the same initial states for comparison, and an HTML report with figures.
//
// Each stage is this same `harbour` executable run as a child process (campaign, train,
// predict), so the demo exercises exactly what a user would type, and every process it starts is
// reaped by libs/launch even when a stage fails.

#include "cli_flags.hpp"
#include "command.hpp"
#include "harbour/common/error.hpp"
#include "harbour/common/parse.hpp"
#include "harbour/config/ship_file.hpp"
#include "harbour/launch/process.hpp"

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using steady = std::chrono::steady_clock;

struct demo_options {
    fs::path out = "out";
    int epochs = 5000;
    int grid_epochs = 300; // 0: no grid
    std::uint64_t seed = 1;
    int domain = -1;
    bool keep = false;
    // Beyond the paper: held-out random scenarios per evaluation (0: the stage is skipped), and
    // harbour improve's rounds of `beyond_round` runs.
    int beyond = 50;
    int beyond_rounds = 2;
    int beyond_round = 16;
    std::vector<double> extra_calm_deg{-82.5, -67.5, 52.5, 82.5};
    std::vector<double> extra_waves_deg{-82.5, -67.5, 37.5, 82.5};
};

struct prediction_case {
    std::string name;
    std::string condition; // "calm" | "waves"
    double heading_deg = 0;
    bool paper = true; // one of Table 4's cases
};

// Runs `harbour ARGS...` as a child; its stderr is passed through with a prefix, its stdout
// collected (and echoed unless `capture_only`). Returns the exit status.
int run_stage(const std::string& name, const std::vector<std::string>& args, std::string* out,
    bool echo_stdout = true)
{
    const std::string self = harbour::cli::executable_dir() + "/harbour";
    harbour::launch::line_sink sink
        = [&](const std::string&, bool is_stderr, const std::string& line) {
              if (is_stderr) {
                  // The children of the stage (plant, logger, ...) are quiet; what reaches here are
                  // progress lines and warnings.
                  std::fprintf(stderr, "  [%s] %s\n", name.c_str(), line.c_str());
                  return;
              }
              if (out != nullptr) {
                  *out += line;
                  *out += '\n';
              }
              if (echo_stdout) {
                  std::printf("  %s\n", line.c_str());
                  std::fflush(stdout);
              }
          };
    harbour::launch::process p({name, self, args, {}}, sink);
    const auto status = p.wait();
    return status.exited ? status.code : 128 + status.signal;
}

std::string fmt(double v, int decimals = 1)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// The report script, report/harbour_report.py in the share directory (installed, or the build
// tree's mirror of scripts/report).
std::string find_report_script()
{
    return harbour::config::find_share_file(
        "report/harbour_report.py", harbour::cli::executable_dir());
}

demo_options parse_options(int argc, char** argv)
{
    cxxopts::Options opts(argv[0],
        "The whole paper in one command: campaigns in calm water and waves, "
        "training, the predictions of Table 4 and a report.");
    opts.add_options()("out", "output directory (models/, harbour.db, report/index.html)",
        cxxopts::value<std::string>()->default_value("out"))("epochs",
        "training epochs of the paper's network (-)",
        cxxopts::value<std::string>()->default_value("5000"))("grid-epochs",
        "epochs of each configuration of the paper's 100-point grid on the calm "
        "data, for Fig. 9 (-; 0: no grid)",
        cxxopts::value<std::string>()->default_value("300"))("seed",
        "seed of splits, initial weights and batch order (-)",
        cxxopts::value<std::string>()->default_value("1"))("domain",
        "first DDS domain id; each stage uses its own from here (default: 110 + pid % "
        "90)",
        cxxopts::value<std::string>())("beyond",
        "held-out random scenarios per evaluation of the beyond-the-paper stage (random starts, "
        "random berths, before and after harbour improve; 0: skip it)",
        cxxopts::value<std::string>()->default_value("50"))("beyond-rounds",
        "harbour improve rounds in that stage", cxxopts::value<std::string>()->default_value("2"))(
        "beyond-round-runs", "runs per improve round in that stage",
        cxxopts::value<std::string>()->default_value("16"))("keep",
        "keep an existing log in DIR (default: start a "
        "new one)")("h,help", "this help");
    const auto parsed = harbour::cli::parse_or_help(opts, argc, argv,
        "Writes DIR/harbour.db (every run), DIR/models/{calm,waves}.json, "
        "DIR/train/<condition>/ (metrics, loss per epoch, dataset), "
        "DIR/predictions.json and DIR/report/index.html. Exit 0 when the four "
        "Table 4 cases dock.\n");
    if (!parsed) {
        std::exit(harbour::common::exit_ok);
    }
    const auto& args = *parsed;
    demo_options o;
    o.out = args["out"].as<std::string>();
    if (o.out.empty()) {
        throw harbour::common::input_error("--out: must not be empty");
    }
    o.epochs = static_cast<int>(
        harbour::common::parse_integer(args["epochs"].as<std::string>(), "--epochs", 1, 1000000));
    o.grid_epochs = static_cast<int>(harbour::common::parse_integer(
        args["grid-epochs"].as<std::string>(), "--grid-epochs", 0, 1000000));
    o.seed = static_cast<std::uint64_t>(
        harbour::common::parse_integer(args["seed"].as<std::string>(), "--seed", 0, 1LL << 62));
    o.domain = args.count("domain") ? static_cast<int>(harbour::common::parse_integer(
                   args["domain"].as<std::string>(), "--domain", 0, 220))
                                    : 110 + static_cast<int>(::getpid() % 90);
    o.keep = args.count("keep") != 0;
    o.beyond = static_cast<int>(
        harbour::common::parse_integer(args["beyond"].as<std::string>(), "--beyond", 0, 100000));
    o.beyond_rounds = static_cast<int>(harbour::common::parse_integer(
        args["beyond-rounds"].as<std::string>(), "--beyond-rounds", 1, 100));
    o.beyond_round = static_cast<int>(harbour::common::parse_integer(
        args["beyond-round-runs"].as<std::string>(), "--beyond-round-runs", 1, 100000));
    return o;
}

int run_demo(int argc, char** argv)
{
    const demo_options o = parse_options(argc, argv);
    const auto t0 = steady::now();
    auto elapsed = [&] { return std::chrono::duration<double>(steady::now() - t0).count(); };
    fs::create_directories(o.out / "models");
    const fs::path out = fs::absolute(o.out);
    const std::string db = (out / "harbour.db").string();
    if (!o.keep) {
        for (const char* suffix : {"", "-wal", "-shm"}) {
            std::error_code ec;
            fs::remove(db + suffix, ec);
        }
    }
    int domain = o.domain;
    auto next_domain = [&] { return std::to_string(domain++ % 221); };
    auto stage_failed = [](const std::string& what, int rc) {
        throw std::runtime_error(what + " failed (exit " + std::to_string(rc) + ")");
    };

    // 1. Campaigns of the demonstrator (paper Table 3).
    // Stages: campaigns, training, predictions, reference runs, [beyond the paper,] report.
    const int stages = o.beyond > 0 ? 6 : 5;
    std::printf(
        "[%5.1f s] 1/%d campaigns: 13 headings in calm water and 13 in waves\n", elapsed(), stages);
    std::fflush(stdout);
    std::string campaign_out;
    int rc = run_stage("campaign",
        {"campaign", "--conditions", "calm,waves", "--db", db, "--quiet", "--domain", next_domain(),
            "--seed", std::to_string(o.seed)},
        &campaign_out, false);
    {
        // Only the closing summary line; the per-run table is in the report.
        const auto pos = campaign_out.find(" of ");
        const auto line_start = campaign_out.rfind('\n', pos);
        const auto line_end = campaign_out.find('\n', pos);
        if (pos != std::string::npos) {
            std::printf("  %s\n",
                campaign_out
                    .substr(line_start == std::string::npos ? 0 : line_start + 1,
                        line_end - (line_start == std::string::npos ? 0 : line_start + 1))
                    .c_str());
        }
    }
    if (rc != 0) {
        std::fputs(campaign_out.c_str(), stdout);
        stage_failed("the demonstrator campaign", rc);
    }

    // 2. The paper's network for each condition, and the grid of Fig. 9 on the calm data.
    struct method {
        std::string name; // as printed
        std::string features; // harbour train --features
        std::string prefix; // of the model and report names
    };
    const std::vector<method> methods
        = {{"harbour (x, y, ψ, u, v, r)", "kinematic", ""}, {"paper (x, y, ψ)", "paper", "paper-"}};
    auto model_path = [&](const method& m, const std::string& cond) {
        return (out / "models" / (m.prefix + cond + ".json")).string();
    };
    std::printf("[%5.1f s] 2/%d training: relu 5×15, %d epochs, random 75/25 split (the paper's), "
                "per condition, with the paper's inputs and with harbour's\n",
        elapsed(), stages, o.epochs);
    std::fflush(stdout);
    // Two recipes, both the paper's 5 × 15 ReLU network for 5000 epochs: the paper's inputs
    // (x, y, ψ), and harbour's (x, y, ψ, u, v, r), which also sees how the boat is moving and
    // so does not drift away in waves (docs/results.md).
    for (const auto& m : methods) {
        for (const char* cond : {"calm", "waves"}) {
            const fs::path rep = out / "train" / (m.prefix + cond);
            fs::create_directories(rep);
            rc = run_stage("train " + m.prefix + cond,
                {"train", "--db", db, "--condition", cond, "--commander", "pilot", "--features",
                    m.features, "--split", "random", "--epochs", std::to_string(o.epochs),
                    "--layers", "5", "--width", "15", "--activation", "relu", "--seed",
                    std::to_string(o.seed), "--out", model_path(m, cond), "--report", rep.string(),
                    "--export-dataset", (rep / "dataset.csv").string()},
                nullptr);
            if (rc != 0) {
                stage_failed(std::string("training on ") + cond + " runs", rc);
            }
        }
    }
    if (o.grid_epochs > 0) {
        std::printf("[%5.1f s]     grid (Fig. 9): 100 configurations × %d epochs on the calm "
                    "runs\n",
            elapsed(), o.grid_epochs);
        std::fflush(stdout);
        const fs::path rep = out / "train" / "grid-calm";
        fs::create_directories(rep);
        rc = run_stage("grid",
            {"train", "--db", db, "--condition", "calm", "--commander", "pilot", "--grid", "paper",
                "--epochs", std::to_string(o.grid_epochs), "--seed", std::to_string(o.seed),
                "--out", (rep / "best.json").string(), "--report", rep.string()},
            nullptr);
        if (rc != 0) {
            stage_failed("the grid search", rc);
        }
    }

    // 3. Predictions: Table 4, then headings nobody tuned for.
    std::vector<prediction_case> cases
        = {{"calm case 1", "calm", 23.3, true}, {"calm case 2", "calm", -38.8, true},
            {"waves case 1", "waves", 55.2, true}, {"waves case 2", "waves", -10.4, true}};
    for (double h : o.extra_calm_deg) {
        cases.push_back({"calm beyond " + fmt(h), "calm", h, false});
    }
    for (double h : o.extra_waves_deg) {
        cases.push_back({"waves beyond " + fmt(h), "waves", h, false});
    }
    std::printf("[%5.1f s] 3/%d predictions: the ANN controller docks from %zu initial states "
                "(4 of Table 4, %zu beyond the paper)\n",
        elapsed(), stages, cases.size(), cases.size() - 4);
    std::fflush(stdout);
    nlohmann::json predictions = nlohmann::json::array();
    for (const auto& m : methods) {
        std::printf("  with %s:\n", m.name.c_str());
        for (const auto& c : cases) {
            std::string json_out;
            const std::string initial = "0,0," + fmt(c.heading_deg);
            rc = run_stage("predict",
                {"predict", "--model", model_path(m, c.condition), "--condition", c.condition,
                    "--initial", initial, "--target", "75,35,15", "--db", db, "--json", "--domain",
                    next_domain()},
                &json_out, false);
            if (rc != 0 && rc != 1) {
                stage_failed("prediction " + c.name, rc);
            }
            nlohmann::json j = nlohmann::json::parse(json_out);
            j["name"] = c.name + (m.prefix.empty() ? "" : ", paper's inputs");
            j["method"] = m.features;
            j["paper_case"] = c.paper;
            j["initial_text"] = "(0, 0, " + fmt(c.heading_deg) + "°)";
            std::printf("  %-34s %-16s %-8s t = %6.1f s  error x %+6.2f m  y %+6.2f m  ψ "
                        "%+6.2f°\n",
                j["name"].get<std::string>().c_str(), j["initial_text"].get<std::string>().c_str(),
                j["outcome"].get<std::string>().c_str(),
                j["time_s"].is_number() ? j["time_s"].get<double>() : NAN,
                j["error"]["x"].get<double>(), j["error"]["y"].get<double>(),
                j["error"]["psi_deg"].get<double>());
            std::fflush(stdout);
            predictions.push_back(j);
        }
    }

    // 4. The demonstrator from the same initial states, to compare paths (Fig. 11, 12).
    std::printf(
        "[%5.1f s] 4/%d the demonstrator from the same initial states\n", elapsed(), stages);
    std::fflush(stdout);
    for (const char* cond : {"calm", "waves"}) {
        std::string headings;
        for (const auto& c : cases) {
            if (c.condition == cond) {
                headings += (headings.empty() ? "" : ",") + fmt(c.heading_deg);
            }
        }
        std::string ref_out;
        rc = run_stage("reference",
            {"campaign", "--conditions", cond, "--headings", headings, "--db", db, "--quiet",
                "--domain", next_domain(), "--seed", std::to_string(o.seed)},
            &ref_out, false);
        if (rc != 0) {
            std::fputs(ref_out.c_str(), stdout);
            stage_failed(std::string("the reference campaign in ") + cond, rc);
        }
    }
    {
        // The reference runs are the last ones of the log, in case order per condition.
        std::string runs_json;
        rc = run_stage("runs", {"runs", "--db", db, "--json"}, &runs_json, false);
        if (rc != 0) {
            stage_failed("listing the runs", rc);
        }
        const auto runs = nlohmann::json::parse(runs_json);
        for (auto& p : predictions) {
            const double h = p["initial"]["psi_deg"].get<double>();
            for (const auto& r : runs) {
                if (r.value("commander", "") == "pilot"
                    && r.value("condition", "") == p["condition"]
                    && std::abs(r["initial"]["psi_deg"].get<double>() - h) < 1e-6) {
                    p["reference_run_id"] = r["run_id"]; // the last one wins: the reference run
                }
            }
        }
    }
    {
        std::ofstream f(out / "predictions.json");
        f << predictions.dump(2) << '\n';
    }

    // 5. Beyond the paper: any start, any berth, before and after harbour improve.
    nlohmann::json beyond_results = nlohmann::json::array();
    if (o.beyond > 0) {
        std::printf("[%5.1f s] 5/%d beyond the paper: %d held-out random starts (and berths), "
                    "before and after %d rounds of harbour improve (%d runs each)\n",
            elapsed(), stages, o.beyond, o.beyond_rounds, o.beyond_round);
        std::fflush(stdout);
        const std::string held_out = "random:" + std::to_string(o.beyond);
        auto evaluate = [&](const std::string& model, bool berths) {
            std::vector<std::string> args
                = {"evaluate", "--model", model, "--condition", "calm", "--starts", held_out,
                    "--vessels", "4", "--json", "--quiet", "--domain", next_domain()};
            if (berths) {
                args.insert(args.end(), {"--berths", "random"});
            }
            std::string json_out;
            const int erc = run_stage("evaluate", args, &json_out, false);
            if (erc != 0) {
                std::fputs(json_out.c_str(), stdout);
                stage_failed("the evaluation of " + model, erc);
            }
            const auto end = json_out.find_last_not_of('\n');
            const auto start = json_out.rfind('\n', end);
            return nlohmann::json::parse(json_out.substr(start == std::string::npos ? 0 : start + 1,
                end - (start == std::string::npos ? 0 : start + 1) + 1));
        };
        struct study {
            std::string name, model, improved;
            bool berths;
        };
        const std::string berth_model = (out / "models" / "berth-calm.json").string();
        {
            // One network in the berth's frame for every berth: trained on the same calm runs.
            const fs::path rep = out / "train" / "berth-calm";
            fs::create_directories(rep);
            rc = run_stage("train berth-calm",
                {"train", "--db", db, "--condition", "calm", "--commander", "pilot", "--features",
                    "berth", "--split", "random", "--epochs", std::to_string(o.epochs), "--layers",
                    "5", "--width", "15", "--activation", "relu", "--seed", std::to_string(o.seed),
                    "--out", berth_model, "--report", rep.string()},
                nullptr);
            if (rc != 0) {
                stage_failed("training the berth-frame network", rc);
            }
        }
        const std::vector<study> studies
            = {{"random starts, calm (harbour's inputs)", model_path(methods[0], "calm"),
                   (out / "models" / "calm-improved.json").string(), false},
                {"random starts and berths, calm (berth frame)", berth_model,
                    (out / "models" / "berth-calm-improved.json").string(), true}};
        for (const auto& st : studies) {
            const auto before = evaluate(st.model, st.berths);
            std::vector<std::string> args = {"improve", "--model", st.model, "--condition", "calm",
                "--starts", "random:" + std::to_string(o.beyond_round), "--rounds",
                std::to_string(o.beyond_rounds), "--db", db, "--out", st.improved, "--vessels", "4",
                "--domain", next_domain()};
            if (st.berths) {
                args.insert(args.end(), {"--berths", "random"});
            }
            std::string improve_out;
            rc = run_stage("improve", args, &improve_out, false);
            if (rc != 0) {
                std::fputs(improve_out.c_str(), stdout);
                stage_failed("harbour improve on " + st.model, rc);
            }
            const auto after = evaluate(st.improved, st.berths);
            std::printf("  %-46s docked %3d/%d before, %3d/%d after improve\n", st.name.c_str(),
                before.value("docked", 0), before.value("total", 0), after.value("docked", 0),
                after.value("total", 0));
            std::fflush(stdout);
            beyond_results.push_back({{"name", st.name}, {"model", st.model},
                {"improved", st.improved}, {"berths", st.berths}, {"rounds", o.beyond_rounds},
                {"round_runs", o.beyond_round}, {"before", before}, {"after", after}});
        }
        std::ofstream f(out / "beyond.json");
        f << beyond_results.dump(2) << '\n';
    }

    // 6. The report.
    std::printf("[%5.1f s] %d/%d report\n", elapsed(), stages, stages);
    std::fflush(stdout);
    {
        std::vector<std::string> args = {find_report_script(), "--db", db, "--out",
            (out / "report").string(), "--predictions", (out / "predictions.json").string()};
        for (const auto& m : methods) {
            for (const std::string cond : {"calm", "waves"}) {
                const std::string key = m.prefix + cond;
                args.push_back("--train-dir");
                args.push_back(key + "=" + (out / "train" / key).string());
                args.push_back("--model");
                args.push_back(key + "=" + model_path(m, cond));
            }
        }
        if (o.grid_epochs > 0) {
            args.push_back("--grid-dir");
            args.push_back("calm=" + (out / "train" / "grid-calm").string());
        }
        if (!beyond_results.empty()) {
            args.push_back("--beyond");
            args.push_back((out / "beyond.json").string());
        }
        harbour::launch::process p({"report", "/usr/bin/python3", args, {}},
            [](const std::string&, bool, const std::string& line) {
                std::printf("  %s\n", line.c_str());
            });
        const auto st = p.wait();
        if (!st.success()) {
            throw std::runtime_error("the report failed (" + st.describe() + ")");
        }
    }

    // Table 4 as the paper has it, with what harbour measured.
    std::printf("\nTable 4 (paper) and harbour's result — target (75 m, 35 m, 15°), ANN "
                "controller in the loop\n");
    std::printf("%-34s %-16s %-7s %8s %9s %9s %9s %6s\n", "case", "initial", "docked", "time_s",
        "err_x_m", "err_y_m", "err_psi", "tol");
    bool harbour_ok = true;
    std::size_t paper_method_docked = 0, paper_method_cases = 0;
    std::size_t beyond_docked = 0, beyond = 0;
    for (const auto& p : predictions) {
        const bool docked = p["docked"].get<bool>();
        const bool ours = p["method"] == "kinematic";
        if (p["paper_case"].get<bool>()) {
            if (ours) {
                harbour_ok = harbour_ok && docked;
            } else {
                ++paper_method_cases;
                paper_method_docked += docked ? 1 : 0;
            }
        } else if (ours) {
            ++beyond;
            beyond_docked += docked ? 1 : 0;
        }
        std::printf("%-34s %-16s %-7s %8.1f %+9.2f %+9.2f %+8.2f° %5.0f%%\n",
            p["name"].get<std::string>().c_str(), p["initial_text"].get<std::string>().c_str(),
            docked ? "yes" : "no", p["time_s"].is_number() ? p["time_s"].get<double>() : NAN,
            p["error"]["x"].get<double>(), p["error"]["y"].get<double>(),
            p["error"]["psi_deg"].get<double>(), p["tolerance"].get<double>() * 100.0);
    }
    std::printf("\nTable 4 with harbour's inputs: %s; with the paper's inputs: %zu of %zu; beyond "
                "the paper (harbour's inputs): %zu of %zu docked. %.0f s in all.\n",
        harbour_ok ? "all four cases docked" : "NOT all four cases docked", paper_method_docked,
        paper_method_cases, beyond_docked, beyond, elapsed());
    for (const auto& b : beyond_results) {
        std::printf("Beyond the paper, %s: docked %d/%d held-out before, %d/%d after %d rounds of "
                    "harbour improve.\n",
            b["name"].get<std::string>().c_str(), b["before"].value("docked", 0),
            b["before"].value("total", 0), b["after"].value("docked", 0),
            b["after"].value("total", 0), b["rounds"].get<int>());
    }
    std::printf("report: %s\n", (out / "report" / "index.html").string().c_str());
    std::fflush(stdout);
    return harbour_ok ? harbour::common::exit_ok : harbour::common::exit_failure;
}

const harbour::cli::registrar reg("demo",
    "the whole paper: campaigns, training, Table 4 predictions and "
    "a report",
    run_demo);

} // namespace
