# Viscous → inertial crossover of the power balance (Sec. V, Eqs. (p), (co), (vis)).
#   gnuplot -e "datadir='DIR'; out='FILE.png'" crossover.gp
# crossover_flow_curves.tsv: one block per δφ (blank-line separated, gnuplot `index`), columns
#   strain_rate x eta_over_eta0 f delta_phi
set terminal pngcairo size 1200,520 enhanced font "DejaVu Sans,11"
set output out
data = datadir."/crossover_flow_curves.tsv"
set multiplot layout 1,2 title "Power balance: η/η_0 = δφ^{-1/γ_φ} f(ε̇/ε̇_{v→i}),  f(x) = 1 + x   (C_1 = C_2 = 1)"
set logscale xy
set grid
set format x "10^{%L}"
set format y "10^{%L}"
set key top left
set xlabel "ε̇ (units η_0 = D = ρ = 1)"
set ylabel "η/η_0"
set title "flow curves at fixed δφ"
plot for [i=0:2] data index i u 1:3 w l lw 2 t sprintf("δφ = %s", word("0.005 0.02 0.08", i+1))
set xlabel "x = ε̇/ε̇_{v→i}"
set ylabel "(η/η_0) / viscous plateau"
set title "collapse onto the scaling function"
plot for [i=0:2] data index i u 2:4 w l lw 4 t sprintf("δφ = %s", word("0.005 0.02 0.08", i+1)), \
     1 + x w l dt 2 lc rgb "black" t "1 + x"
unset multiplot
