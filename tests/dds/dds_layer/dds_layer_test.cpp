// harbour::dds against a real Cyclone DDS, in one process on private domains.

#include "harbour/dds/dds.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace dds = harbour::dds;
using namespace std::chrono_literals;

namespace {

harbour_msg_ShipState make_state(const char* vessel, long long step)
{
    harbour_msg_ShipState s{};
    dds::set_string(s.vessel_id, vessel);
    s.run_id = 7;
    s.step = step;
    s.t = 0.1 * static_cast<double>(step);
    s.x = 1.5 * static_cast<double>(step);
    s.psi = -0.25;
    return s;
}

// Takes from `rd` until `n` samples arrived or `timeout` passed, waking on a read condition.
template <class T>
std::vector<T> take_n(const dds::participant& pp, const dds::reader<T>& rd, std::size_t n,
    std::chrono::milliseconds timeout)
{
    dds::read_condition rc(rd);
    dds::waitset ws(pp);
    ws.attach(rc, 1);
    std::vector<T> got;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
        ws.wait(deadline - std::chrono::steady_clock::now());
        rd.take(got);
    }
    return got;
}

} // namespace

TEST(dds_layer, write_read_round_trip_in_order)
{
    dds::participant pp(10);
    dds::topic<harbour_msg_ShipState> topic(pp);
    dds::writer<harbour_msg_ShipState> wr(pp, topic, dds::qos::state_stream());
    dds::reader<harbour_msg_ShipState> rd(pp, topic, dds::qos::state_stream());
    ASSERT_TRUE(wr.wait_for_readers(1, 5s));
    ASSERT_TRUE(rd.wait_for_writers(1, 5s));
    constexpr int count = 500; // more than one take batch
    for (int k = 0; k < count; ++k) {
        wr.write(make_state("boat1", k));
    }
    const auto got = take_n(pp, rd, count, 5000ms);
    ASSERT_EQ(got.size(), static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
        EXPECT_EQ(got[k].step, k);
        EXPECT_DOUBLE_EQ(got[k].x, 1.5 * k);
        EXPECT_EQ(dds::get_string(got[k].vessel_id), "boat1");
    }
    EXPECT_EQ(wr.publication_matched().current_count, 1u);
}

TEST(dds_layer, keyed_instances_keep_last_per_vessel)
{
    dds::participant pp(11);
    dds::topic<harbour_msg_DockingGoal> topic(pp);
    dds::writer<harbour_msg_DockingGoal> wr(pp, topic, dds::qos::latched());
    dds::reader<harbour_msg_DockingGoal> rd(pp, topic, dds::qos::latched());
    ASSERT_TRUE(wr.wait_for_readers(1, 5s));
    harbour_msg_DockingGoal g{};
    for (const auto& [vessel, x] :
        std::vector<std::pair<const char*, double>>{{"boat1", 1}, {"boat2", 2}, {"boat1", 3}}) {
        dds::set_string(g.vessel_id, vessel);
        g.x = x;
        wr.write(g);
    }
    wr.wait_for_acks(5s);
    std::vector<harbour_msg_DockingGoal> got;
    rd.take(got);
    // KEEP_LAST 1 per instance: boat1's first goal was replaced by its second.
    ASSERT_EQ(got.size(), 2u);
    double boat1 = 0, boat2 = 0;
    for (const auto& s : got) {
        (dds::get_string(s.vessel_id) == "boat1" ? boat1 : boat2) = s.x;
    }
    EXPECT_EQ(boat1, 3.0);
    EXPECT_EQ(boat2, 2.0);
}

TEST(dds_layer, transient_local_late_joiner_gets_history)
{
    dds::participant pp(12);
    dds::topic<harbour_msg_RunEvent> ev_topic(pp);
    dds::topic<harbour_msg_RunControl> rc_topic(pp);
    dds::writer<harbour_msg_RunEvent> ev_wr(pp, ev_topic, dds::qos::events());
    dds::writer<harbour_msg_RunControl> rc_wr(pp, rc_topic, dds::qos::latched());
    harbour_msg_RunEvent ev{};
    dds::set_string(ev.vessel_id, "boat1");
    for (unsigned run = 1; run <= 5; ++run) {
        ev.run_id = run;
        ev.kind = harbour_msg_EVENT_STARTED;
        ev_wr.write(ev);
        ev.kind = harbour_msg_EVENT_DOCKED;
        ev_wr.write(ev);
    }
    harbour_msg_RunControl rc{};
    dds::set_string(rc.vessel_id, "boat1");
    for (unsigned run = 1; run <= 3; ++run) {
        rc.run_id = run;
        rc_wr.write(rc);
    }
    // Readers created only now: events keep their whole history, run control only the latest.
    dds::reader<harbour_msg_RunEvent> ev_rd(pp, ev_topic, dds::qos::events());
    dds::reader<harbour_msg_RunControl> rc_rd(pp, rc_topic, dds::qos::latched());
    const auto events = take_n(pp, ev_rd, 10, 5000ms);
    ASSERT_EQ(events.size(), 10u);
    for (std::size_t i = 0; i < events.size(); ++i) {
        EXPECT_EQ(events[i].run_id, i / 2 + 1);
        EXPECT_EQ(
            events[i].kind, i % 2 == 0 ? harbour_msg_EVENT_STARTED : harbour_msg_EVENT_DOCKED);
    }
    const auto controls = take_n(pp, rc_rd, 1, 5000ms);
    ASSERT_EQ(controls.size(), 1u);
    EXPECT_EQ(controls[0].run_id, 3u);
}

TEST(dds_layer, error_names_the_call_and_the_code)
{
    dds::participant pp(13);
    dds::topic<harbour_msg_ShipState> topic(pp);
    dds::qos_profile bad;
    bad.keep_last(0); // a history of depth 0 is not a valid QoS
    try {
        dds::writer<harbour_msg_ShipState> wr(pp, topic, bad);
        FAIL() << "a writer with history depth 0 was created";
    } catch (const dds::error& e) {
        EXPECT_EQ(e.call(), "dds_create_writer");
        EXPECT_LT(e.code(), 0);
        const std::string what = e.what();
        EXPECT_NE(what.find("dds_create_writer: "), std::string::npos) << what;
        EXPECT_NE(what.find(dds_strretcode(e.code())), std::string::npos) << what;
    }
    try {
        dds::participant out_of_range(100000); // beyond DDSI's domain id range
        FAIL() << "participant on domain 100000 was created";
    } catch (const dds::error& e) {
        EXPECT_EQ(e.call(), "dds_create_participant");
    }
    harbour_msg_ShipState s{};
    EXPECT_THROW(dds::set_string(s.vessel_id, std::string(32, 'a')), std::length_error);
    EXPECT_NO_THROW(dds::set_string(s.vessel_id, std::string(31, 'a')));
}

TEST(dds_layer, waitset_wakes_on_guard_and_times_out)
{
    dds::participant pp(14);
    dds::guard_condition guard(pp);
    dds::waitset ws(pp);
    ws.attach(guard, 42);
    // Nothing triggered: a short wait returns empty after about its timeout.
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(ws.wait(50ms).empty());
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 45ms);

    std::thread t([&] {
        std::this_thread::sleep_for(50ms);
        guard.trigger();
    });
    const auto woke = ws.wait(dds::forever);
    t.join();
    ASSERT_EQ(woke.size(), 1u);
    EXPECT_EQ(woke[0], 42);
    EXPECT_TRUE(guard.take());
    EXPECT_FALSE(guard.triggered());
}

TEST(dds_layer, shutdown_signal_triggers_the_guard)
{
    dds::participant pp(15);
    dds::guard_condition guard(pp);
    dds::waitset ws(pp);
    ws.attach(guard, 1);
    dds::shutdown_signals signals;
    signals.notify(guard);
    EXPECT_FALSE(dds::shutdown_signals::requested());
    std::thread t([] {
        std::this_thread::sleep_for(50ms);
        std::raise(SIGTERM);
    });
    const auto woke = ws.wait(5s);
    t.join();
    ASSERT_EQ(woke.size(), 1u);
    EXPECT_TRUE(dds::shutdown_signals::requested());
    EXPECT_EQ(dds::shutdown_signals::signal_number(), SIGTERM);
}

TEST(dds_layer, liveliness_lost_when_writer_goes)
{
    dds::participant pp(16);
    dds::participant other(16);
    dds::topic<harbour_msg_ShipCommand> topic(pp);
    dds::topic<harbour_msg_ShipCommand> other_topic(other);
    dds::reader<harbour_msg_ShipCommand> rd(pp, topic, dds::qos::state_stream());
    rd.set_status_mask(DDS_LIVELINESS_CHANGED_STATUS);
    dds::waitset ws(pp);
    ws.attach(rd, 3);
    auto wr = std::make_unique<dds::writer<harbour_msg_ShipCommand>>(
        other, other_topic, dds::qos::state_stream());
    harbour_msg_ShipCommand c{};
    dds::set_string(c.vessel_id, "boat1");
    ASSERT_TRUE(wr->wait_for_readers(1, 5s));
    wr->write(c); // automatic liveliness: alive once matched
    const auto until_alive = std::chrono::steady_clock::now() + 5s;
    while (
        rd.liveliness_changed().alive_count < 1 && std::chrono::steady_clock::now() < until_alive) {
        ws.wait(100ms);
    }
    ASSERT_EQ(rd.liveliness_changed().alive_count, 1u);
    wr.reset();
    const auto until_gone = std::chrono::steady_clock::now() + 5s;
    while (
        rd.liveliness_changed().alive_count > 0 && std::chrono::steady_clock::now() < until_gone) {
        ws.wait(100ms);
    }
    EXPECT_EQ(rd.liveliness_changed().alive_count, 0u);
}

TEST(dds_layer, take_each_reads_unbounded_strings)
{
    dds::participant pp(17);
    dds::topic<harbour_msg_ModelUpdate> topic(pp);
    dds::writer<harbour_msg_ModelUpdate> wr(pp, topic, dds::qos::latched());
    std::string json(10000, 'x');
    json.front() = '{';
    json.back() = '}';
    harbour_msg_ModelUpdate m{};
    dds::set_string(m.vessel_id, "boat1");
    dds::set_string(m.model_id, "mlp");
    m.version = 4;
    m.model_json = json.data();
    wr.write(m);
    dds::reader<harbour_msg_ModelUpdate> rd(pp, topic, dds::qos::latched());
    dds::read_condition rc(rd);
    dds::waitset ws(pp);
    ws.attach(rc, 1);
    std::string got;
    unsigned version = 0;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (got.empty() && std::chrono::steady_clock::now() < deadline) {
        ws.wait(100ms);
        rd.take_each([&](const harbour_msg_ModelUpdate& s, const dds_sample_info_t&) {
            got = s.model_json;
            version = s.version;
        });
    }
    EXPECT_EQ(got, json);
    EXPECT_EQ(version, 4u);
}

TEST(dds_layer, data_available_callback_takes_on_the_receive_path)
{
    dds::participant pp(18);
    dds::topic<harbour_msg_ShipCommand> topic(pp);
    dds::writer<harbour_msg_ShipCommand> wr(pp, topic, dds::qos::state_stream());
    dds::reader<harbour_msg_ShipCommand> rd(pp, topic, dds::qos::state_stream());
    dds::guard_condition done(pp);
    dds::waitset ws(pp);
    ws.attach(done, 1);
    std::mutex m;
    std::vector<long long> steps;
    rd.on_data_available([&] {
        std::lock_guard lock(m);
        rd.take_each([&](const harbour_msg_ShipCommand& c, const dds_sample_info_t&) {
            steps.push_back(c.step);
            if (c.step == 99) {
                done.trigger();
            }
            if (c.step == 100) {
                throw std::runtime_error("bad sample in callback");
            }
        });
    });
    ASSERT_TRUE(wr.wait_for_readers(1, 5s));
    harbour_msg_ShipCommand c{};
    dds::set_string(c.vessel_id, "boat1");
    for (long long k = 0; k < 100; ++k) {
        c.step = k;
        wr.write(c);
    }
    ASSERT_EQ(ws.wait(5s).size(), 1u);
    {
        std::lock_guard lock(m);
        ASSERT_EQ(steps.size(), 100u);
        for (long long k = 0; k < 100; ++k) {
            EXPECT_EQ(steps[static_cast<std::size_t>(k)], k);
        }
    }
    EXPECT_NO_THROW(rd.rethrow_callback_error());
    // An exception in the callback does not unwind through Cyclone; it is kept for the owner.
    c.step = 100;
    wr.write(c);
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    bool thrown = false;
    while (!thrown && std::chrono::steady_clock::now() < deadline) {
        try {
            rd.rethrow_callback_error();
            std::this_thread::sleep_for(5ms);
        } catch (const std::runtime_error& e) {
            thrown = std::string(e.what()) == "bad sample in callback";
        }
    }
    EXPECT_TRUE(thrown);
}

// The monitor profile: a best-effort, keep-last observer (a dashboard) matches the lockstep's
// reliable writers, sees the newest samples, and never makes them wait for it.
TEST(dds_layer, monitor_reader_sees_the_newest_and_never_holds_the_writer)
{
    dds::participant pp(19);
    dds::topic<harbour_msg_ShipState> topic(pp);
    dds::writer<harbour_msg_ShipState> wr(pp, topic, dds::qos::state_stream_nonblocking());
    dds::reader<harbour_msg_ShipState> monitor(pp, topic, dds::qos::monitor(4));
    ASSERT_TRUE(wr.wait_for_readers(1, 5s));
    harbour_msg_ShipState s{};
    dds::set_string(s.vessel_id, "boat1");
    // Far more than any writer history holds unacknowledged, with nobody taking: a reliable
    // reader that never acknowledged would make try_write fail long before the end.
    std::size_t refused = 0;
    for (long long k = 0; k < 20000; ++k) {
        s.step = k;
        refused += wr.try_write(s) ? 0 : 1;
    }
    EXPECT_EQ(refused, 0u);
    std::vector<harbour_msg_ShipState> got;
    for (int i = 0; i < 100 && got.empty(); ++i) {
        std::this_thread::sleep_for(10ms);
        monitor.take(got);
    }
    ASSERT_FALSE(got.empty());
    EXPECT_LE(got.size(), 4u); // KEEP_LAST 4: the rest was overwritten, not queued
    EXPECT_EQ(got.back().step, 19999);
}
