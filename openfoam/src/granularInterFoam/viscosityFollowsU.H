/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

Description
    granular: "viscosityFollowsU yes" in PIMPLE. After each pressure
    corrector but the last, the viscosity is corrected from the new U and p
    (for muINonlocal: the fluidity solved again) and the momentum matrix
    assembled again with it, so that the viscosity is updated nCorrectors
    times per outer corrector instead of once. With the fluidity lagging one
    outer corrector behind U the nonlocal Q moves with the number of
    viscosity updates per unit time, not with the pressure correctors
    (docs/nonlocal.md). Off, nothing of this runs.

\*---------------------------------------------------------------------------*/

if (viscosityFollowsU && !pimple.finalInnerIter())
{
    mixture.correct();
    UEqn = momentumMatrix();
}

// ************************************************************************* //
