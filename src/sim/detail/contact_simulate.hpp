#pragma once
// simulate() with SimulationSetup::contact: free and constrained phases, make and break (sim/simulate.hpp).
#include "flexlink/sim/simulate.hpp"

namespace flexlink::detail {

//! The contact run simulate() hands over to when setup.contact is active. InputError for what it does not model
//! (a plant that is not the multilink model, drive states, noise, delays, the exact path).
SimulationResult simulate_contact(const Plant& plant, const SimulationSetup& setup, Controller* controller);

//! The contact columns the table ends with: contact, lambda1…, gap1… (one of each per surface).
std::vector<std::string> contact_columns(std::size_t surfaces);

}  // namespace flexlink::detail
