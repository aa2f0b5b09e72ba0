// diagnostics.cpp - /diagnostics (the class: ros_bridge.h): the levels are health.h's.
// ERROR when the bench cannot do its job (a latched fault, a backend fault, the loop far
// off its rate); WARN when it does it with less margin (overruns, a sensor left out,
// currents at their limits, frames refused, no real-time scheduling); OK otherwise.
#include "ros_bridge.h"

namespace maglev {

void Bench::on_diag_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	if (health_period_take(&period_, &bench_) && diag_)
		diag_->force_update();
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
	const bool rec = fn == health_loop && rec_;
	if (rec)
		recorder_get_stats(rec_, &rs);
	struct health_input in;
	health_input_of(&in, &period_, &bench_, rec ? &rs : nullptr, &sim_faults_,
			node_goals_rejected_);
	fn(&in, &health_);
	copy_health(health_, st);
}

// The bench's service names: ERROR for a while after one was found taken by another
// node (check_service_owners), with which and by whom; it was registered again.
void Bench::diag_names(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	health_names_status(&names_, ros::WallTime::now().toSec(), &health_);
	copy_health(health_, st);
}

} // namespace maglev
