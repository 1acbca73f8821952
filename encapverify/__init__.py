"""encapverify: exact checks of swarm target-encapsulation parameters.

Checks the premises of Lemmas V.2 (safety), V.3 (no deadlock) and V.5 (liveness) of
Sinhmar and Kress-Gazit, "Decentralized Control of Minimalistic Robotic Swarms For
Guaranteed Target Encapsulation", for a parameter file, exactly.
"""

__version__ = "0.1.0"
