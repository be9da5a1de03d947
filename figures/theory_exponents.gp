# Exponents of the scaling theory against θe, with the numbers the paper prints marked at the
# θe values it uses. Draws only: the data comes from jamscale-verify (figures/data/).
#   gnuplot -e "datadir='DIR'; out='FILE.png'" theory_exponents.gp
# Columns of exponents_vs_theta_e.tsv: theta_e gamma_mu gamma_z gamma_ell ell_over_phi
#   inv_y_mu inv_gamma_phi alpha_N lever_vs_dmu lever_vs_dz   (all as the paper writes them, > 0)
set terminal pngcairo size 1200,520 enhanced font "DejaVu Sans,11"
set output out
data = datadir."/exponents_vs_theta_e.tsv"
printed = datadir."/paper_printed.tsv"
set multiplot layout 1,2 title "Exponents of DeGiuli, Düring, Lerner \\& Wyart (2015) as functions of θ_e"
set xlabel "θ_e"
set grid
set key top left font ",10" spacing 1.1
set xrange [0:1]
set arrow 1 from 0.44, graph 0 to 0.44, graph 1 nohead dt 2 lc rgb "gray40"
set arrow 2 from 0.42311, graph 0 to 0.42311, graph 1 nohead dt 3 lc rgb "gray60"
set ylabel "exponent"
set title "constitutive and coordination exponents"
set yrange [0.1:1.45]
plot data u 1:2 w l lw 2 t "γ_μ = α_μ = γ_φ = α_φ", \
     data u 1:3 w l lw 2 t "γ_z", \
     data u 1:4 w l lw 2 t "γ_ℓ = α_ℓ", \
     data u 1:5 w l lw 2 t "γ_ℓ/γ_φ", \
     data u 1:6 w l lw 2 t "1/y_μ (δz ∼ δφ^{1/y_μ})", \
     printed u 1:($2 < 1 ? $2 : 1/0) w p pt 7 ps 1.2 lc rgb "black" t "printed in the paper"
set title "viscosity, lever and finite-size exponents"
set yrange [1:3.7]
plot data u 1:7 w l lw 2 t "1/γ_φ = γ_{ε̇}", \
     data u 1:8 w l lw 2 t "α_N = y_μ", \
     data u 1:9 w l lw 2 t "|𝓛 ∼ δμ^x|", \
     data u 1:10 w l lw 2 t "|𝓛 ∼ δz^x|", \
     printed u 1:($2 >= 1 ? $2 : 1/0) w p pt 7 ps 1.2 lc rgb "black" t "printed in the paper"
unset multiplot
