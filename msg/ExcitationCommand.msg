# Change the aerodynamic excitation Q1 on the blade (paper Table 1) from the next step on.

string PHASE_PAPER=paper            # Q1 = F0 sin(EO w(t) t), the paper's literal form
string PHASE_INTEGRATED=integrated  # Q1 = F0 sin(EO theta(t)), theta = integral of w dt

float64 amplitude      # F0 [N], >= 0
float64 engine_order   # EO, excitations per revolution [-], > 0
string phase_form      # PHASE_PAPER or PHASE_INTEGRATED; empty keeps the current form
