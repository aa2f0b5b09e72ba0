// diagnostics.cpp - /diagnostics (the class: ros_bridge.h): the levels are health.h's.
// ERROR when the bench cannot do its job (a latched fault, a backend fault, the loop far
// off its rate); WARN when it does it with less margin (overruns, a sensor left out,
// currents at their limits, frames refused, no real-time scheduling); OK otherwise.
#include "ros_bridge.h"

namespace maglev {

void Bench::on_diag_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	Diag &d = diag_s_;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	d.have_prev = d.s.cycle > 0;
	d.prev = d.s;
	d.s = s;
	d.can_prev = d.can;
	if (bench_.can)
		hw_socketcan_stats(bench_.can, &d.can);
	if (diag_)
		diag_->force_update();
}

// The five parts' health is the application layer's (health.h); the node copies it.
struct health_input Bench::health_input_of(struct recorder_stats *rs) const
{
	const Diag &d = diag_s_;
	struct health_input in = {};
	in.bench = &bench_;
	in.s = &d.s;
	in.prev = d.have_prev ? &d.prev : nullptr;
	in.can = bench_.can ? &d.can : nullptr;
	in.can_prev = bench_.can && d.have_prev ? &d.can_prev : nullptr;
	if (rs && rec_) {
		recorder_get_stats(rec_, rs);
		in.rec = rs;
	}
	in.injected = bench_.can ? nullptr : &sim_faults_;
	in.node_goals_rejected = node_goals_rejected_;
	return in;
}

namespace {
void copy_health(const struct health_status &h, diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using D = diagnostic_msgs::DiagnosticStatus;
	static_assert(int(HEALTH_OK) == int(D::OK) && int(HEALTH_WARN) == int(D::WARN) &&
			      int(HEALTH_ERROR) == int(D::ERROR),
		      "health levels are diagnostic_msgs' levels");
	st.summary(static_cast<unsigned char>(h.level), h.message);
	for (int k = 0; k < h.n; k++)
		st.add(h.values[k].key, h.values[k].value);
}
} // namespace

// One of the five parts (health_loop, ...), from the period's snapshots.
void Bench::diag_part(void (*fn)(const struct health_input *, struct health_status *),
		      diagnostic_updater::DiagnosticStatusWrapper &st)
{
	// the recorder's counters only for the loop's part, the one that reports them (each
	// read takes the recorder's lock)
	struct recorder_stats rs;
	const struct health_input in = health_input_of(fn == health_loop ? &rs : nullptr);
	fn(&in, &health_);
	copy_health(health_, st);
}

// The bench's service names: ERROR for a while after one was found taken by another
// node (check_service_owners), with which and by whom; it was registered again.
void Bench::diag_names(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using diagnostic_msgs::DiagnosticStatus;
	st.add("services taken and registered again", names_taken_count_);
	if (health_names_in_error(names_taken_count_, names_taken_at_s_,
				  ros::WallTime::now().toSec()))
		st.summary(DiagnosticStatus::ERROR, "another node registered the bench's service " +
							    names_taken_ + "; registered again");
	else
		st.summary(DiagnosticStatus::OK, "every service of the bench is its own");
}

} // namespace maglev
