"""Delayed networks: graphs (`graphs`) and link and leader specifications
(`specs`), node models (`nodes`), `Network` (`network`) with its two build
paths (`diagram`: block diagram, `vectorised`: vectorised core), structure
checks, agreement measures and the network Lyapunov-Krasovskii function."""

from .graphs import chain_graph, lattice_graph, ring_graph
from .specs import Leader, Link
from .network import Network, consensus_network, random_delays
from .structure import (StructureCheck, StructureReport, check_bidirectional,
                        check_connected, check_discrete_weights,
                        check_leader_gains, check_leader_reachability,
                        check_node_scaled_gains, check_rings,
                        check_structure, check_symmetric_gains)
from .agreement import (Agreement, agreement, agreement_error,
                        agreement_value, time_to_agreement)
from .lyapunov import LyapunovKrasovskii, network_lyapunov
from .switching import (Schedule, SwitchingNetwork, random_schedule,
                        schedule)

__all__ = [
    "Schedule", "SwitchingNetwork", "random_schedule", "schedule",
    "Network", "Leader", "Link", "consensus_network", "random_delays",
    "chain_graph", "ring_graph", "lattice_graph",
    "StructureCheck", "StructureReport", "check_connected",
    "check_bidirectional", "check_symmetric_gains", "check_rings",
    "check_node_scaled_gains", "check_leader_reachability",
    "check_leader_gains", "check_discrete_weights", "check_structure",
    "Agreement", "agreement", "agreement_error", "time_to_agreement",
    "agreement_value",
    "LyapunovKrasovskii", "network_lyapunov",
]
