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

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "muILaw.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granular::muILaw::muILaw(const dictionary& coeffs)
:
    mus_(0),
    dmu_(0),
    I0_(1),
    d_("d", dimLength, 1),
    rhos_("rho_s", dimDensity, 1)
{
    read(coeffs);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::granular::muILaw::read(const dictionary& coeffs)
{
    coeffs.readEntry("mu_s", mus_);
    coeffs.readEntry("dmu", dmu_);
    coeffs.readEntry("I_0", I0_);
    d_.read(coeffs);
    rhos_.read(coeffs);

    if (mus_ < 0 || dmu_ < 0 || I0_ <= 0 || d_.value() <= 0 || rhos_.value() <= 0)
    {
        FatalIOErrorInFunction(coeffs)
            << "mu(I) law needs mu_s >= 0, dmu >= 0, I_0 > 0, d > 0 and"
            << " rho_s > 0; got mu_s " << mus_ << ", dmu " << dmu_
            << ", I_0 " << I0_ << ", d " << d_.value()
            << ", rho_s " << rhos_.value() << exit(FatalIOError);
    }
}


Foam::tmp<Foam::volScalarField> Foam::granular::muILaw::I
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
) const
{
    // A velocity scale far below any flow's keeps I finite where p+ = 0
    const dimensionedScalar pressureVelocityMin("uMin", dimVelocity, 1e-12);
    return gammaDot*d_/max(sqrt(pPlus/rhos_), pressureVelocityMin);
}


Foam::tmp<Foam::volScalarField> Foam::granular::muILaw::mu
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
) const
{
    const volScalarField shearTerm(gammaDot*d_);
    return mus_ + dmu_*shearTerm/(I0_*sqrt(pPlus/rhos_) + shearTerm);
}


// ************************************************************************* //
