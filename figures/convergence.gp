# Hard-limit convergence as error against run time: for each observable, the soft engine's total
# relative error sqrt(sigma^2 + Delta^2)/|hard value| at each p/k (filled) and the hard engine's
# own relative error (open; none where the hard value is extrapolated), against the run time.
# Draws only.
#   gnuplot -e "data='F.tsv'; out='F.png'; ttl='...'; n=4; names='mu phi z L'" convergence.gp
# data blocks (one per observable, two blank lines apart): runtime_s, relative_error, p_over_k
set terminal pngcairo size 900,720 enhanced font "DejaVu Sans,11"
set output out
set logscale xy
set grid
set key below box maxrows 4
set title ttl noenhanced
set xlabel "run time (s)"
set ylabel "relative error as an estimate of the hard-particle value" noenhanced
plot for [k=0:n-1] data index k u 1:($3 > 0 ? $2 : 1/0) w lp pt 7 ps 1.3 lc k+1 t word(names, k+1)." soft (p/k decreasing)" noenhanced, \
     for [k=0:n-1] data index k u 1:($3 == 0 ? $2 : 1/0) w p pt 6 ps 2 lw 2 lc k+1 t word(names, k+1)." hard" noenhanced
