#pragma once
// `fgctl bench arrival`: arrival judged on seeded families of worlds (arrival_worlds.h), for ERG+PSC
// and FG-NMPC at several horizons, with each navigation field mode, known and sensed maps.
namespace fg::fgctl {

int bench_arrival(int argc, char** argv, int first);

}  // namespace fg::fgctl
