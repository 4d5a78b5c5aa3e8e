#include "harbour/client/client_node.hpp"

#include "harbour/dds/signals.hpp"
#include "harbour/node/convert.hpp"
#include "harbour/node/outlet.hpp"

#include <optional>

namespace harbour::client {

namespace {
namespace ep = protocol::endpoint;
using clock = std::chrono::steady_clock;

struct pending_exit {
    std::string name, how;
    bool is_plant = false, is_logger = false;
};
} // namespace

struct client_node::impl {
    client_options opt;
    dds::node n;
    dds::topic<harbour_msg_DockingGoal> t_goal;
    dds::topic<harbour_msg_RunControl> t_control;
    dds::topic<harbour_msg_RunEvent> t_event;
    dds::writer<harbour_msg_DockingGoal> w_goal;
    dds::writer<harbour_msg_RunControl> w_control;
    dds::reader<harbour_msg_RunEvent> r_event;
    dds::read_condition c_event;
    node::presence_link presence;
    node::outlet out;
    std::vector<protocol::run_event> events;
    // The plan being run, if any.
    std::optional<protocol::run_client> client;
    std::function<void(std::size_t, const protocol::run_result&)> progress;
    std::vector<pending_exit> exits; // told by another thread, handled on the loop's
    protocol::actions acts;

    explicit impl(client_options o)
        : opt(std::move(o))
        , n(opt.domain, opt.dds_config)
        , t_goal(n.pp())
        , t_control(n.pp())
        , t_event(n.pp())
        , w_goal(n.pp(), t_goal, dds::qos::latched_record())
        , w_control(n.pp(), t_control, dds::qos::latched_record())
        , r_event(n.pp(), t_event, dds::qos::events())
        , c_event(r_event)
        , presence(n, opt.name, opt.roles, opt.vessel)
    {
        out.n = &n;
        out.goal = &w_goal;
        out.control = &w_control;
        presence.add(ep::event_reader, r_event);
        presence.add(ep::control_writer, w_control);
        presence.add(ep::goal_writer, w_goal);
        n.on_trigger(c_event, [this] { take_events(); });
        n.on_timer([this](clock::time_point now) { tick(now); },
            [this]() -> std::optional<clock::time_point> {
                return client ? client->next_deadline() : std::nullopt;
            });
    }

    ~impl() { n.close(); }

    void flush() { out.flush(acts); }

    void report()
    {
        if (!client) {
            return;
        }
        for (const auto i : client->take_finished()) {
            if (progress) {
                progress(i, client->results()[i]);
            }
        }
    }

    void take_events()
    {
        const auto now = clock::now();
        r_event.take_each([&](const harbour_msg_RunEvent& m, const dds_sample_info_t&) {
            auto e = node::to_domain(m);
            if (client) {
                client->on_event(e, now, acts);
            }
            events.push_back(std::move(e));
        });
        flush();
        report();
    }

    void tick(clock::time_point now)
    {
        if (!client) {
            return;
        }
        for (const auto& x : exits) {
            client->on_process_exit(x.name, x.how, x.is_plant, x.is_logger, now, acts);
        }
        exits.clear();
        if (dds::shutdown_signals::requested()) {
            client->stop(
                "interrupted by signal " + std::to_string(dds::shutdown_signals::signal_number()),
                now, acts);
        }
        client->on_tick(now, acts);
        flush();
        report();
    }
};

client_node::client_node(client_options options)
    : impl_(std::make_unique<impl>(std::move(options)))
{
}

client_node::~client_node() = default;

dds::node& client_node::node()
{
    return impl_->n;
}

node::presence_link& client_node::presence()
{
    return impl_->presence;
}

void client_node::start()
{
    impl_->presence.start();
}

std::vector<protocol::run_result> client_node::run_plan(const protocol::client_settings& settings,
    std::vector<protocol::planned_run> plan,
    const std::function<void(std::size_t, const protocol::run_result&)>& progress)
{
    auto& m = *impl_;
    {
        auto lock = m.n.lock();
        m.client.emplace(settings, std::move(plan));
        m.progress = progress;
        m.client->start(clock::now(), m.acts);
        m.flush();
    }
    // A signal makes run_until return; the client then STOPs what is going on, once.
    while (!m.n.run_until([&] { return m.client->done(); }, std::nullopt)) {
        auto lock = m.n.lock();
        m.tick(clock::now());
        if (m.client->done() || m.n.stopping()) {
            break;
        }
    }
    auto lock = m.n.lock();
    m.report();
    return m.client->results();
}

void client_node::process_exited(
    const std::string& name, const std::string& how, bool is_plant, bool is_logger)
{
    impl_->n.guarded([&] { impl_->exits.push_back(pending_exit{name, how, is_plant, is_logger}); });
    impl_->n.wake();
}

std::string client_node::stop_reason()
{
    auto lock = impl_->n.lock();
    return impl_->client ? impl_->client->stop_reason() : std::string();
}

void client_node::publish(const protocol::actions& a)
{
    auto lock = impl_->n.lock();
    impl_->out.publish(a);
}

bool client_node::pump_until(const std::function<bool()>& pred, std::chrono::nanoseconds timeout)
{
    return impl_->n.run_until(pred, clock::now() + timeout);
}

const std::vector<protocol::run_event>& client_node::events() const
{
    return impl_->events;
}

} // namespace harbour::client
